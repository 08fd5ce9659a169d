// catenary-record: subscribes to a broker and writes every message as a line of a recorded
// log (docs/log-tools.md), t = receive time (wall clock, epoch s), until SIGINT/SIGTERM, the
// duration or the count. Exit codes: 0 ok, 1 the run failed (write error, no connection),
// 2 usage or input error. Message on stderr.
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "broker_options.h"
#include "catenary/wire/recorded_log.h"
#include "catenary/mqtt/client.h"
#include "cli.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitUsage = 2;

// Set by the handler only; the main loop acts on it.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenary-record: records MQTT messages into a log (JSON Lines)"};
  std::string out_file, prefix;
  std::vector<std::string> filters;
  double duration_s = 0;
  long count = 0;
  catenary::tools::BrokerCli broker;
  app.set_version_flag("--version", std::string("catenary-record ") + CATENARY_VERSION);
  app.add_option("--out", out_file, "the log to write (appended to when it exists)")->required();
  app.add_option("--topic", filters, "subscribe to FILTER (repeatable; default <prefix>/in/# or #)");
  app.add_option("--prefix", prefix, "topic prefix for the default filter, e.g. catenary/yaoqiao/main");
  app.add_option("--duration", duration_s, "stop after S seconds")->check(CLI::PositiveNumber);
  app.add_option("--count", count, "stop after N messages")->check(CLI::PositiveNumber);
  catenary::tools::add_broker_options(app, broker);
  if (const auto exit_code = catenary::tools::parse_command_line(app, argc, argv, "catenary-record")) return *exit_code;
  if (filters.empty()) filters.push_back(prefix.empty() ? "#" : prefix + "/in/#");
  if (!catenary::tools::check_topic_filters(filters, "catenary-record")) return kExitUsage;
  std::string error;
  auto options = catenary::tools::to_mqtt_options(broker, "catenary-record", &error);
  if (!options) {
    std::cerr << "catenary-record: " << error << '\n';
    return kExitUsage;
  }
  for (const auto& f : filters) options->subscriptions.push_back({f, 1});
  // A long backlog while the disk is slow is kept rather than dropped: up to a million
  // messages or 1 GiB.
  options->inbox_capacity = 1000000;
  options->inbox_max_bytes = std::size_t{1} << 30;

  std::ofstream out(out_file, std::ios::binary | std::ios::app);
  if (!out) {
    std::cerr << "catenary-record: " << out_file << ": cannot open for writing\n";
    return kExitUsage;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  catenary::mqtt::MqttClient client(*options);
  if (!client.start(&error)) {
    std::cerr << "catenary-record: " << error << '\n';
    return kExitUsage;
  }
  const auto start = std::chrono::steady_clock::now();
  bool announced = false;
  long written = 0;
  int status = kExitOk;
  while (!g_stop) {
    if (!announced && client.connected()) {
      std::cerr << "catenary-record: connected, subscribed to";
      for (const auto& f : filters) std::cerr << ' ' << f;
      std::cerr << std::endl;
      announced = true;
    }
    if (duration_s > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration_s))
      break;
    if (count > 0 && written >= count) break;
    auto m = client.pop_message(std::chrono::milliseconds(50));
    if (!m) {
      out.flush();
      continue;
    }
    catenary::wire::LogRecord r;
    r.receive_time_s = std::chrono::duration<double>(m->received.time_since_epoch()).count();
    r.topic = m->topic;
    r.payload = m->payload;
    if (m->retain) r.retain = true;
    if (!catenary::wire::write_log_record(out, r)) {
      std::cerr << "catenary-record: " << out_file << ": write failed\n";
      status = kExitRunFailed;
      break;
    }
    ++written;
  }
  client.stop();
  out.flush();
  if (!out && status == kExitOk) {
    std::cerr << "catenary-record: " << out_file << ": write failed\n";
    status = kExitRunFailed;
  }
  const auto stats = client.stats();
  std::cerr << "catenary-record: recorded " << written << " messages to " << out_file << ", dropped "
            << stats.dropped_oversize + stats.dropped_inbox_full << "\n";
  return status;
}
