// catenary-synth end to end: the built tool, spawned.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "catenary/wire/recorded_log.h"
#include "synth_test_support.h"

namespace catenary::synth {
namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path path;
  Dir() {
    path = fs::temp_directory_path() / ("catenary-synth-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
};

int run(const std::string& args, const fs::path& err) {
  const std::string cmd = std::string(CATENARY_SYNTH_PATH) + " " + args + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path write_scenario(const Dir& d, const nlohmann::json& doc) {
  const fs::path p = d.path / "scenario.json";
  std::ofstream(p) << doc.dump(2);
  return p;
}

TEST(SynthTool, TheSameScenarioWritesAByteIdenticalLogAndAnotherSeedAnother) {
  Dir d;
  const fs::path sc = write_scenario(d, test::small_scenario());
  const fs::path a = d.path / "a.log", b = d.path / "b.log", c = d.path / "c.log", err = d.path / "err";
  ASSERT_EQ(run("--scenario " + sc.string() + " --out " + a.string(), err), 0) << slurp(err);
  ASSERT_EQ(run("--scenario " + sc.string() + " --out " + b.string(), err), 0) << slurp(err);
  ASSERT_EQ(run("--scenario " + sc.string() + " --out " + c.string() + " --seed 99", err), 0) << slurp(err);
  const std::string la = slurp(a);
  EXPECT_GT(la.size(), 100000u);
  EXPECT_EQ(la, slurp(b));
  EXPECT_NE(la, slurp(c));
  // Every line is a record of the contract, in time order.
  std::ifstream in(a);
  wire::LogReader reader(in);
  double last = 0;
  size_t n = 0;
  for (auto line = reader.next(); line.kind != wire::LogLine::Kind::kEnd; line = reader.next()) {
    ASSERT_EQ(line.kind, wire::LogLine::Kind::kRecord) << line.error;
    EXPECT_GE(line.record.receive_time_s, last);
    last = line.record.receive_time_s;
    ++n;
  }
  EXPECT_GT(n, 1000u);
}

TEST(SynthTool, ABadScenarioNamesTheKeyPathAndWritesNothing) {
  Dir d;
  nlohmann::json doc = test::small_scenario();
  doc["equalizer"]["noise_mpa"] = "loud";
  doc["faults"] = {{{"type", "stop"}, {"channel", "sheave-7-deflection"}}};
  const fs::path sc = write_scenario(d, doc);
  const fs::path out = d.path / "out.log", err = d.path / "err";
  EXPECT_EQ(run("--scenario " + sc.string() + " --out " + out.string(), err), 2);
  const std::string msg = slurp(err);
  EXPECT_NE(msg.find("/equalizer/noise_mpa"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/faults/0/channel"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path), fs::directory_iterator{}), 2);  // scenario + err
}

TEST(SynthTool, UsageErrorsExitTwo) {
  Dir d;
  EXPECT_EQ(run("--out " + (d.path / "x.log").string(), d.path / "err"), 2);
  EXPECT_EQ(run("--scenario /nonexistent.json --out " + (d.path / "x.log").string(), d.path / "err"), 2);
  EXPECT_FALSE(fs::exists(d.path / "x.log"));
}

}  // namespace
}  // namespace catenary::synth
