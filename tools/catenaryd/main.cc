// catenaryd: the condition-monitoring daemon (docs/daemon.md). A thin main over
// catenary::daemon; exit codes 0 ok, 1 runtime failure, 2 usage or configuration error.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "catenary/alarm/installation.h"
#include "catenary/config/daemon_config.h"
#include "catenary/daemon/broker_options.h"
#include "catenary/daemon/daemon.h"
#include "catenary/daemon/history_options.h"
#include "catenary/daemon/signals.h"
#include "catenary/history/history_output.h"
#include "catenary/mqtt/password_file.h"
#include "catenary/service/replay.h"
#include "shared_identity.h"

namespace {

using catenary::daemon::kExitFailure;
using catenary::daemon::kExitOk;
using catenary::daemon::kExitUsage;

int check_config(const std::string& file) {
  std::string error;
  const auto config = catenary::config::load_daemon_config(file, &error);
  if (!config) {
    std::cerr << error << (error.empty() || error.back() != '\n' ? "\n" : "");
    return kExitUsage;
  }
  catenary::json::Problems problems;
  catenary::daemon::check_client_options(catenary::daemon::client_options(config->broker), problems);
  std::string why;
  const auto& broker = config->broker;
  if (!broker.password_file.empty()) {
    if (why = catenary::daemon::secret_file_problem(broker.password_file, "password file"); !why.empty())
      problems.add("/broker/password_file", why);
    else if (!catenary::mqtt::read_password_file(broker.password_file, &why))
      problems.add("/broker/password_file", why);
  }
  if (!broker.tls.key_file.empty())
    if (why = catenary::daemon::secret_file_problem(broker.tls.key_file, "TLS key file"); !why.empty())
      problems.add("/broker/tls/key_file", why);
  if (!problems.empty()) {
    std::cerr << problems.text(file);
    return kExitUsage;
  }
  // Several hoists on one box: another configuration beside this one must not share its
  // client id, prefix or state directory (warnings, not errors).
  for (const auto& w : catenary::tools::shared_identity_warnings(file, *config)) std::cerr << w << '\n';
  if (broker.tls.insecure_skip_verify)
    std::cerr << file << ": /broker/tls/insecure_skip_verify: warning: the broker's certificate and host name "
                 "are NOT verified: anyone on the path can impersonate the broker and read or forge alarms; "
                 "only for a lab (set it to false and give tls/ca_file)\n";
  const auto& m = config->monitor;
  std::cout << file << ": ok: hoist " << m.hoist.site << "/" << m.hoist.hoist << " (" << m.hoist.rope_count()
            << " ropes), prefix " << m.topic_prefix << ", broker " << config->broker.host << ":"
            << config->broker.port << ", " << m.rules.size() << " alarms, state in " << config->state_dir << "\n";
  // The installation id and the last run the state directory holds (docs/interface.md, "Event
  // identity"): for a comparison with what a receiver sees.
  const auto installation = catenary::alarm::read_installation(config->state_dir, &why);
  if (installation)
    std::cout << file << ": installation " << installation->id << ", last run " << installation->run << "\n";
  else
    std::cout << file << ": no installation id read: " << why << "\n";
  return kExitOk;
}

int replay(const std::string& config_file, const std::string& log, const std::string& out,
           const std::string& history_file) {
  std::string error;
  auto config = catenary::config::load_daemon_config(config_file, &error);
  if (!config) {
    std::cerr << error << "\n";
    return kExitUsage;
  }
  // --history FILE: the trip history of the log, as the daemon writes it (its forecast and
  // warnings go into the output too).
  std::vector<catenary::service::Output*> outputs;
  std::unique_ptr<catenary::history::HistoryOutput> history;
  if (!history_file.empty()) {
    catenary::config::add_forecast_rules(*config);
    history = catenary::history::HistoryOutput::open(catenary::daemon::history_options(*config, history_file), &error);
    if (!history) {
      std::cerr << "catenaryd: --history: " << error << "\n";
      return kExitUsage;
    }
    outputs.push_back(history.get());
  }
  const int rc = catenary::service::run_replay(config->monitor, log, out, &error, outputs);
  if (history) {
    const auto& c = history->history().counters();
    std::fprintf(stderr, "history %s: %llu trips written, %llu write failures%s%s\n", history_file.c_str(),
                 static_cast<unsigned long long>(c.trips_written), static_cast<unsigned long long>(c.write_failures),
                 history->history().last_error().empty() ? "" : ": ", history->history().last_error().c_str());
  }
  if (rc != 0 && !error.empty()) std::cerr << "catenaryd: " << error << "\n";
  return rc;
}

int run(const std::string& config_file) {
  catenary::daemon::install_signal_handlers();
  std::string error;
  int code = kExitFailure;
  auto daemon = catenary::daemon::Daemon::create(config_file, &error, &code);
  if (!daemon) {
    std::cerr << "catenaryd: " << error << (error.empty() || error.back() != '\n' ? "\n" : "");
    return code;
  }
  return daemon->run();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenaryd " CATENARY_VERSION
               ": condition monitoring of multi-rope friction hoist catenaries over MQTT"};
  app.set_version_flag("--version", std::string("catenaryd ") + CATENARY_VERSION);
  std::string config_file = "/etc/catenaryd/catenaryd.json";
  std::string check_file, log_file, out_file, history_file;
  app.add_option("--config", config_file, "configuration file (run, --replay)")->capture_default_str();
  auto* check = app.add_option("--check-config", check_file,
                               "validate a configuration file: every problem with its key path, exit 2 if bad");
  auto* replay_opt = app.add_option("--replay", log_file,
                                    "replay a recorded log (JSON Lines) through the pipeline, no broker");
  app.add_option("--out", out_file, "with --replay: write the published messages here (default stdout)")
      ->needs(replay_opt);
  app.add_option("--history", history_file,
                 "with --replay: write the log's trip history to this SQLite file (docs/history.md)")
      ->needs(replay_opt);
  check->excludes(replay_opt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  if (!check_file.empty()) return check_config(check_file);
  if (*replay_opt) return replay(config_file, log_file, out_file, history_file);
  return run(config_file);
}
