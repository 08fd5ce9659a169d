// catenary-replay: publishes a recorded log into a broker (docs/log-tools.md): at its
// original timing, faster, or as fast as possible, QoS 1, waiting for every acknowledgement
// before it exits. Exit codes: 0 every message acknowledged, 1 some failed or were not
// acknowledged (or no connection), 2 usage or input error. Message on stderr.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "broker_options.h"
#include "catenary/wire/recorded_log.h"
#include "catenary/json/reader.h"
#include "catenary/mqtt/client.h"
#include "catenary/mqtt/topic.h"
#include "cli.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitUsage = 2;

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

bool matches_any(const std::vector<std::string>& filters, const std::string& topic) {
  if (filters.empty()) return true;
  for (const std::string& f : filters)
    if (catenary::mqtt::topic_matches(f, topic)) return true;
  return false;
}

// The payload with its time fields ("t0" or "t", when numbers) moved by offset_s. A payload
// that is not a JSON object with such a field is sent unchanged (a bad payload stays bad).
std::string shift_payload(const std::string& payload, double offset_s) {
  if (offset_s == 0) return payload;
  auto doc = catenary::json::parse_text(payload, nullptr);
  if (!doc || !doc->is_object()) return payload;
  bool changed = false;
  for (const char* key : {"t0", "t"}) {
    auto it = doc->find(key);
    if (it != doc->end() && it->is_number()) {
      *it = it->get<double>() + offset_s;
      changed = true;
    }
  }
  return changed ? doc->dump() : payload;
}

double epoch_now_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenary-replay: publishes a recorded log into an MQTT broker"};
  std::string log_file;
  double speed = 1;
  bool fast = false, shift_to_now = false;
  std::vector<std::string> filters;
  int loops = 1;
  double ack_timeout_s = 30, connect_timeout_s = 10;
  catenary::tools::BrokerCli broker;
  app.set_version_flag("--version", std::string("catenary-replay ") + CATENARY_VERSION);
  app.add_option("LOG", log_file, "the recorded log (JSON Lines)")->required()->check(CLI::ExistingFile);
  auto* speed_opt = app.add_option("--speed", speed, "replay X times faster than recorded")
                        ->check(CLI::PositiveNumber);
  app.add_flag("--as-fast-as-possible", fast, "publish without waiting between messages")->excludes(speed_opt);
  app.add_option("--topic", filters, "publish only topics matching FILTER (MQTT wildcards + #; repeatable)");
  app.add_flag("--shift-to-now", shift_to_now, "shift every time (t, t0) so the first message is now");
  app.add_option("--loop", loops, "replay the log N times, each shifted by its span")->check(CLI::Range(1, 1000000));
  app.add_option("--ack-timeout", ack_timeout_s, "wait at most S s for the acknowledgements at the end")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--connect-timeout", connect_timeout_s, "give up when not connected after S s")
      ->check(CLI::PositiveNumber)->capture_default_str();
  catenary::tools::add_broker_options(app, broker);
  if (const auto exit_code = catenary::tools::parse_command_line(app, argc, argv, "catenary-replay")) return *exit_code;
  if (!catenary::tools::check_topic_filters(filters, "catenary-replay")) return kExitUsage;
  std::string error;
  auto options = catenary::tools::to_mqtt_options(broker, "catenary-replay", &error);
  if (!options) {
    std::cerr << "catenary-replay: " << error << '\n';
    return kExitUsage;
  }
  options->max_inflight = 100;

  // The log, read first: bad lines are reported with their numbers and skipped.
  std::ifstream in(log_file, std::ios::binary);
  if (!in) {
    std::cerr << "catenary-replay: " << log_file << ": cannot open\n";
    return kExitUsage;
  }
  std::vector<catenary::wire::LogRecord> records;
  size_t skipped = 0, filtered = 0;
  catenary::wire::LogReader reader(in);
  for (auto line = reader.next(); line.kind != catenary::wire::LogLine::Kind::kEnd; line = reader.next()) {
    if (line.kind != catenary::wire::LogLine::Kind::kRecord) {
      std::cerr << "catenary-replay: " << log_file << ": " << line.error << " (skipped)\n";
      ++skipped;
      continue;
    }
    if (!matches_any(filters, line.record.topic)) {
      ++filtered;
      continue;
    }
    records.push_back(std::move(line.record));
  }

  std::atomic<uint64_t> acked{0}, failed{0};
  catenary::mqtt::Handlers handlers;
  handlers.on_delivered = [&](int, bool ok, int) { (ok ? acked : failed).fetch_add(1); };
  catenary::mqtt::MqttClient client(*options, handlers);
  if (!client.start(&error)) {
    std::cerr << "catenary-replay: " << error << '\n';
    return kExitUsage;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto connect_deadline = std::chrono::steady_clock::now() +
                                std::chrono::duration<double>(connect_timeout_s);
  while (!client.connected() && !g_stop) {
    if (std::chrono::steady_clock::now() > connect_deadline) {
      std::cerr << "catenary-replay: not connected to " << options->host << ":" << options->port
                << " after " << connect_timeout_s << " s\n";
      client.stop();
      return kExitRunFailed;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  uint64_t published = 0, rejected = 0;
  if (!records.empty()) {
    const double first_t = records.front().receive_time_s;
    const double span = records.back().receive_time_s - first_t;
    const double loop_shift = std::ceil(span) + 1.0;  // each loop later by the span (whole s) + 1 s
    const double base_offset = shift_to_now ? epoch_now_s() - first_t : 0.0;
    const auto wall_start = std::chrono::steady_clock::now();
    for (int loop = 0; loop < loops && !g_stop; ++loop) {
      const double offset = base_offset + loop * loop_shift;
      for (const auto& r : records) {
        if (g_stop) break;
        if (!fast) {
          const double due = (r.receive_time_s - first_t + loop * loop_shift) / speed;
          std::this_thread::sleep_until(wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(due)));
        }
        const std::string payload = shift_payload(r.payload, offset);
        auto result = client.publish(r.topic, payload, 1, r.retain.value_or(false));
        if (result.accepted()) {
          ++published;
        } else {
          ++rejected;
          std::cerr << "catenary-replay: " << r.topic << ": not published: " << result.error << '\n';
        }
      }
    }
  }

  // Nothing is lost before exit: wait for every acknowledgement (bounded).
  const auto ack_deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(ack_timeout_s);
  while (acked.load() + failed.load() < published && std::chrono::steady_clock::now() < ack_deadline && !g_stop)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  client.stop();
  const uint64_t unacked = published - std::min<uint64_t>(published, acked.load() + failed.load());
  std::cerr << "catenary-replay: published " << acked.load() << " (acknowledged), skipped " << skipped
            << " bad lines, filtered out " << filtered << ", failed " << failed.load() + rejected + unacked
            << "\n";
  return failed.load() + rejected + unacked == 0 ? kExitOk : kExitRunFailed;
}
