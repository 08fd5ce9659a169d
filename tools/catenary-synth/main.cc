// catenary-synth: writes a recorded log of a scenario's trips, made with the model
// (docs/scenarios.md). A thin main over catenary::synth; the log format is the ingest
// writer's. Exit codes: 0 ok, 1 the run failed, 2 usage or input error (message on stderr).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <unistd.h>

#include "catenary/wire/recorded_log.h"
#include "catenary/synth/generator.h"
#include "catenary/synth/scenario_reader.h"

namespace {
constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitUsage = 2;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenary-synth: a recorded log of a hoist's trips, synthesized with the model"};
  std::string scenario_file, out_file;
  std::uint64_t seed = 0;
  app.set_version_flag("--version", std::string("catenary-synth ") + CATENARY_VERSION);
  app.add_option("--scenario", scenario_file, "scenario file (docs/scenarios.md)")->required();
  app.add_option("--out", out_file, "the recorded log to write (JSON Lines)")->required();
  auto* seed_opt = app.add_option("--seed", seed, "overrides the scenario's seed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "catenary-synth: " << e.what() << "\nRun with --help for more information.\n";
    return kExitUsage;
  }

  std::string error;
  auto scenario = catenary::synth::load_scenario_file(scenario_file, &error);
  if (!scenario) {
    std::cerr << error;
    return kExitUsage;
  }
  if (seed_opt->count()) scenario->seed = seed;
  const catenary::synth::GenerateResult result = catenary::synth::generate(*scenario);
  if (!result.ok) {
    std::cerr << "catenary-synth: " << scenario_file << ": " << result.message << '\n';
    return kExitUsage;  // the scenario cannot be run (trips outside the shaft, model failed)
  }

  // Written to a temporary file next to the log, renamed at the end: no half log on failure.
  const std::string tmp = out_file + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::cerr << "catenary-synth: " << tmp << ": cannot open for writing\n";
      return kExitRunFailed;
    }
    for (const auto& r : result.records) {
      catenary::wire::LogRecord rec{r.receive_time_s, r.topic, r.payload, std::nullopt};
      if (!catenary::wire::write_log_record(out, rec)) {
        std::cerr << "catenary-synth: " << tmp << ": write failed\n";
        out.close();
        std::remove(tmp.c_str());
        return kExitRunFailed;
      }
    }
    out.flush();
    if (!out) {
      std::cerr << "catenary-synth: " << tmp << ": write failed\n";
      std::remove(tmp.c_str());
      return kExitRunFailed;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out_file, ec);
  if (ec) {
    std::cerr << "catenary-synth: " << out_file << ": " << ec.message() << '\n';
    std::remove(tmp.c_str());
    return kExitRunFailed;
  }
  std::cerr << "catenary-synth: " << out_file << ": " << result.records.size() << " messages, "
            << result.plan.trips.size() << " trips, " << result.plan.duration_s << " s\n";
  return kExitOk;
}
