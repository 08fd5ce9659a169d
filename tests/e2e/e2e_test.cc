// The bundled scenarios end to end through a real broker, with the built binaries as child
// processes: catenary-synth writes the scenario's log; mosquitto (tests/support) on a loopback
// port; catenaryd with config/catenaryd.json pointed at it ("clock": "event", a temporary
// state directory, a unique client id); a persistent-session subscriber collecting every
// event/alarm and the alarm/# states; catenary-record recording the inputs while
// catenary-replay feeds the log at xSPEED with --shift-to-now. Then `catenaryd --replay` of
// the original log (the bundled configuration) and of the recorded one (the event-clock
// configuration). The raised sets (alarms whose event went active) must:
//   - each satisfy the scenario's `expect` (raise ⊆ raised ⊆ raise ∪ may_raise, nothing of
//     not_raise / not_raise_types), exactly as tests/service/scenario_replay_test.cc does;
//   - be equal: through the broker = direct replay = direct replay of the recorded log.
// CATENARY_E2E_SPEED overrides the replay speed (default 10, 4 under sanitizers).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "catenary/mqtt/client.h"
#include "child_process.h"
#include "mosquitto_broker.h"
#include "text_file.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kSource = CATENARY_SOURCE_DIR;
const std::string kPrefix = "catenary/yaoqiao/main";  // the scenarios' and the configuration's

// x10 keeps up on 2 cores with another test busy on one of them (x20 does only on an idle
// machine: catenaryd's inbox of 10000 messages overflows while it waits for the model runs,
// x40 overflows even then). The sanitizer builds' catenaryd is several times slower.
double replay_speed() {
  if (const char* s = std::getenv("CATENARY_E2E_SPEED")) {
    const double v = std::atof(s);
    if (v > 0) return v;
  }
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return 4;
#else
  return 10;
#endif
}

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The SCADA side: a persistent-session subscriber (fixed id, session expiry) collecting every
// event/alarm, the retained alarm/# states, the status and estimate/health.
class Collector {
 public:
  Collector(int port, const std::string& id) {
    mqtt::Options o;
    o.host = "127.0.0.1";
    o.port = port;
    o.client_id = id;
    o.session_expiry_s = 600;
    o.backoff.min_s = 0.1;
    o.backoff.max_s = 0.5;
    o.inbox_capacity = 100000;
    o.subscriptions = {{kPrefix + "/event/alarm", 1}, {kPrefix + "/alarm/#", 1},
                       {kPrefix + "/status", 1}, {kPrefix + "/estimate/health", 0}};
    client_ = std::make_unique<mqtt::MqttClient>(o);
    started_ = client_->start(&error_);
    if (started_) {
      thread_ = std::thread([this] {
        while (!stop_) {
          if (auto m = client_->pop_message(50ms)) {
            std::lock_guard lock(mu_);
            messages_.push_back(std::move(*m));
          }
        }
      });
    }
  }
  ~Collector() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (client_) client_->stop();
  }
  Collector(const Collector&) = delete;
  Collector& operator=(const Collector&) = delete;

  bool started() const { return started_; }
  const std::string& error() const { return error_; }
  bool connected() const { return client_->connected(); }
  std::vector<mqtt::Message> messages() const {
    std::lock_guard lock(mu_);
    return messages_;
  }
  bool wait_for(const std::function<bool(const mqtt::Message&)>& pred, std::chrono::milliseconds timeout) const {
    return eventually([&] {
      std::lock_guard lock(mu_);
      return std::any_of(messages_.begin(), messages_.end(), pred);
    }, timeout);
  }

 private:
  std::unique_ptr<mqtt::MqttClient> client_;
  bool started_ = false;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mu_;
  std::vector<mqtt::Message> messages_;
};

std::string alarm_name(const json& event) {
  return event.value("type", std::string()) + "/" + event.value("subject", std::string());
}

// The raised set of a `catenaryd --replay` output file: alarms with an event/alarm going active.
std::set<std::string> raised_in_replay_output(const std::string& file) {
  std::set<std::string> raised;
  for (const std::string& line : read_lines(file)) {
    const json j = parse(line);
    if (!j.is_object() || j.value("topic", std::string()) != kPrefix + "/event/alarm") continue;
    const json e = parse(j.value("payload", std::string()));
    if (e.is_object() && e.value("active", false)) raised.insert(alarm_name(e));
  }
  return raised;
}

// The oldest and the newest sample time in a recorded log: over the payloads, t0 and
// t0 + (n - 1) dt, or t.
std::pair<double, double> sample_time_span(const std::string& file) {
  double oldest = 0, newest = 0;
  auto see = [&](double a, double b) {
    oldest = oldest == 0 ? a : std::min(oldest, a);
    newest = std::max(newest, b);
  };
  for (const std::string& line : read_lines(file)) {
    const json r = parse(line);
    if (!r.is_object() || !r.contains("payload") || !r["payload"].is_string()) continue;
    const json p = parse(r["payload"].get<std::string>());
    if (!p.is_object()) continue;
    if (p.contains("t0") && p["t0"].is_number() && p.contains("v") && p["v"].is_array()) {
      const double dt = p.contains("dt") && p["dt"].is_number() ? p["dt"].get<double>() : 0;
      const double t0 = p["t0"].get<double>();
      see(t0, t0 + dt * double(std::max<size_t>(p["v"].size(), 1) - 1));
    } else if (p.contains("t") && p["t"].is_number()) {
      see(p["t"].get<double>(), p["t"].get<double>());
    }
  }
  return {oldest, newest};
}

// The first lines of a log that hold a word, for a failure message a CI log shows whole.
std::string lines_with(const std::string& log, const std::string& word, std::size_t at_most = 10) {
  std::string out;
  std::size_t n = 0, begin = 0;
  while (begin < log.size() && n < at_most) {
    const std::size_t end = std::min(log.find('\n', begin), log.size());
    const std::string_view line(log.data() + begin, end - begin);
    if (line.find(word) != std::string_view::npos) {
      out.append(line).append("\n");
      ++n;
    }
    begin = end + 1;
  }
  return out;
}

// As tests/service/scenario_replay_test.cc: raise ⊆ raised ⊆ raise ∪ may_raise, and nothing
// of not_raise / not_raise_types.
// first_events: the first event of each raised alarm, when known (through the broker), so that
// a failure says what the alarm said and when.
void expect_exactly(const std::string& label, const std::set<std::string>& raised, const json& e,
                    const std::map<std::string, json>& first_events = {}, double t0_s = 0) {
  auto said = [&](const std::string& a) {
    const auto it = first_events.find(a);
    if (it == first_events.end()) return std::string();
    return " (at +" + std::to_string(it->second.value("t", 0.0) - t0_s) + " s of the log: " +
           it->second.value("message", std::string()) + "; " + it->second.value("degraded", json()).dump() + ")";
  };
  auto list = [&](const char* key) {
    std::vector<std::string> v;
    if (e.contains(key))
      for (const auto& a : e[key]) v.push_back(a.get<std::string>());
    return v;
  };
  std::set<std::string> allowed;
  for (const char* key : {"raise", "may_raise"})
    for (const std::string& a : list(key)) allowed.insert(a);
  for (const std::string& a : list("raise")) EXPECT_TRUE(raised.count(a)) << label << ": not raised: " << a;
  for (const std::string& a : raised) {
    EXPECT_TRUE(allowed.count(a)) << label << ": raised but not expected: " << a << said(a);
    for (const std::string& n : list("not_raise")) EXPECT_NE(a, n) << label;
    for (const std::string& t : list("not_raise_types"))
      EXPECT_NE(a.substr(0, a.find('/')), t) << label << ": " << a << said(a);
  }
}

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& a : s) out += (out.empty() ? "" : " ") + a;
  return out.empty() ? "(none)" : out;
}

class BundledScenarioThroughBroker : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_BROKER();
  }
};

TEST_P(BundledScenarioThroughBroker, RaisesTheSameAlarmsAsDirectReplayAndAsItsRecording) {
  const std::string name = GetParam();
  const double speed = replay_speed();
  TempDir dir("catenary-e2e");
  const std::string tag = name + "-" + std::to_string(getpid());
  const auto t_start = Clock::now();
  std::map<std::string, double> phase_s;

  // The scenario's log and expectation.
  const std::string scenario_file = kSource + "/config/scenarios/" + name + ".json";
  const json expect = parse(read_text(scenario_file)).value("expect", json::object());
  const std::string log = dir.file(name + ".log");
  ASSERT_EQ(run_bounded({CATENARY_SYNTH_BINARY, "--scenario", scenario_file, "--out", log}, dir.file("synth.txt"),
                        60s),
            0)
      << read_text(dir.file("synth.txt"));
  const std::size_t lines = read_lines(log).size();
  ASSERT_GT(lines, 1000u);

  // The broker, the configuration pointed at it, the subscriber, the recorder, the daemon.
  MosquittoBroker broker;
  std::string error;
  ASSERT_TRUE(broker.start(&error)) << error;
  json config = parse(read_text(kSource + "/config/catenaryd.json"));
  ASSERT_TRUE(config.is_object());
  config["hoist_file"] = kSource + "/config/hoists/yaoqiao.json";
  config["broker"]["port"] = broker.port();
  config["broker"]["client_id"] = "catenaryd-e2e-" + tag;
  config["broker"]["reconnect_min_s"] = 0.1;
  config["broker"]["reconnect_max_s"] = 0.5;
  config["state_dir"] = dir.file("state");
  config["clock"] = "event";
  const std::string config_file = dir.file("catenaryd.json");
  std::ofstream(config_file) << config.dump(2);

  Collector scada(broker.port(), "e2e-scada-" + tag);
  ASSERT_TRUE(scada.started()) << scada.error();
  ASSERT_TRUE(eventually([&] { return scada.connected(); }, 10s));
  std::this_thread::sleep_for(300ms);  // the SUBACK: the first events must not be missed

  const std::string recorded = dir.file("recorded.log");
  ChildProcess recorder({CATENARY_RECORD_BINARY, "--port", std::to_string(broker.port()), "--client-id",
                         "e2e-rec-" + tag, "--prefix", kPrefix, "--out", recorded},
                        dir.file("record.txt"));
  ASSERT_TRUE(recorder.started());
  ASSERT_TRUE(eventually([&] { return recorder.log().find("connected, subscribed") != std::string::npos; }, 10s))
      << recorder.log();

  ChildProcess daemon({CATENARYD_BINARY, "--config", config_file}, dir.file("catenaryd.txt"));
  ASSERT_TRUE(daemon.started());
  ASSERT_TRUE(scada.wait_for([](const mqtt::Message& m) {
    return m.topic == kPrefix + "/status" && parse(m.payload).value("state", "") == "online";
  }, 10s)) << daemon.log();
  std::this_thread::sleep_for(300ms);  // the recorder's and the daemon's SUBACKs

  // The log through the broker at xspeed, shifted to now.
  const auto t_replay = Clock::now();
  const double span_s = 210;  // every bundled scenario is about 207 s
  const int replay_rc = run_bounded({CATENARY_REPLAY_BINARY, log, "--port", std::to_string(broker.port()),
                                     "--client-id", "e2e-replay-" + tag, "--speed", std::to_string(speed),
                                     "--shift-to-now"},
                                    dir.file("replay.txt"),
                                    std::chrono::milliseconds(static_cast<long>(1000 * (span_s / speed + 60))));
  phase_s["broker replay"] = seconds_since(t_replay);
  ASSERT_EQ(replay_rc, 0) << read_text(dir.file("replay.txt"));
  EXPECT_NE(read_text(dir.file("replay.txt")).find("published " + std::to_string(lines) + " (acknowledged)"),
            std::string::npos)
      << read_text(dir.file("replay.txt"));

  // catenaryd has handled everything once its estimate/health counts every message.
  const bool caught_up = scada.wait_for([&](const mqtt::Message& m) {
    if (m.topic != kPrefix + "/estimate/health") return false;
    return parse(m.payload).value("messages", std::uint64_t{0}) >= lines;
  }, 30s);
  phase_s["catch-up after the replay"] = seconds_since(t_replay) - phase_s["broker replay"];
  EXPECT_TRUE(caught_up) << "catenaryd did not count all " << lines << " messages\n" << daemon.log();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait_or_kill(15s), 0) << daemon.log();
  recorder.signal(SIGINT);
  EXPECT_EQ(recorder.wait_or_kill(15s), 0) << recorder.log();
  const std::string daemon_log = daemon.log();
  EXPECT_EQ(daemon_log.find("refused"), std::string::npos) << lines_with(daemon_log, "refused");
  EXPECT_EQ(daemon_log.find("dropped"), std::string::npos) << lines_with(daemon_log, "dropped");

  // Every event the daemon issued reached the subscriber: ids 1..max, none missing. Each
  // retained state carries the id of the transition that made it, so the largest of those is
  // the last id issued (0: a scenario without a single transition, as a repaired hoist is).
  std::map<std::uint64_t, json> events;
  std::uint64_t last_issued = 0;
  const bool all_events = eventually([&] {
    events.clear();
    last_issued = 0;
    for (const auto& m : scada.messages()) {
      const json e = parse(m.payload);
      if (!e.is_object()) continue;
      if (m.topic.rfind(kPrefix + "/alarm/", 0) == 0 && e.contains("event_id") && e["event_id"].is_number_unsigned())
        last_issued = std::max(last_issued, e["event_id"].get<std::uint64_t>());
      if (m.topic != kPrefix + "/event/alarm") continue;
      if (e.contains("id") && e["id"].is_number_unsigned()) events[e["id"].get<std::uint64_t>()] = e;
    }
    if (events.empty()) return last_issued == 0;
    return events.begin()->first == 1 && events.rbegin()->first == events.size() && events.size() == last_issued;
  }, 5s);
  EXPECT_TRUE(all_events) << events.size() << " events, ids " << (events.empty() ? 0 : events.begin()->first)
                          << ".." << (events.empty() ? 0 : events.rbegin()->first) << "; last issued " << last_issued;

  // The raised set through the broker. After the log ends the daemon's clock runs on with the
  // wall clock and every stream turns stale: what it raised after the newest sample
  // (+ 0.25 s, half the smallest staleness threshold) lies outside the log.
  const std::size_t recorded_lines = read_lines(recorded).size();
  EXPECT_EQ(recorded_lines, lines) << "catenary-record missed messages";
  const auto [log_start_s, log_end_s] = sample_time_span(recorded);
  const double cut_s = log_end_s + 0.25;
  std::set<std::string> via_broker, after_end;
  for (const auto& [id, e] : events) {
    if (!e.value("active", false)) continue;
    (e.value("t", 0.0) <= cut_s ? via_broker : after_end).insert(alarm_name(e));
  }
  // After the end only stale streams, or a change of severity of an alarm raised before.
  for (const auto& a : after_end)
    EXPECT_TRUE(a.rfind("sensor/", 0) == 0 || via_broker.count(a)) << "raised after the end of the log: " << a;
  // The retained alarm/# state of each raised alarm was seen active.
  std::set<std::string> retained_active;
  for (const auto& m : scada.messages()) {
    if (m.topic.rfind(kPrefix + "/alarm/", 0) != 0) continue;
    const json s = parse(m.payload);
    if (s.is_object() && s.value("active", false)) retained_active.insert(alarm_name(s));
  }
  for (const auto& a : via_broker) EXPECT_TRUE(retained_active.count(a)) << "no active alarm/" << a << " state";

  // Direct replays, side by side: the original log (the bundled configuration, wall clock =
  // the log's t) and the recorded one (the same event-clock configuration as the daemon).
  const auto t_direct = Clock::now();
  {
    ChildProcess direct({CATENARYD_BINARY, "--config", kSource + "/config/catenaryd.json", "--replay", log,
                         "--out", dir.file("direct.out")},
                        dir.file("direct.txt"));
    ChildProcess again({CATENARYD_BINARY, "--config", config_file, "--replay", recorded, "--out",
                        dir.file("recorded.out")},
                       dir.file("recorded.txt"));
    EXPECT_EQ(direct.wait_or_kill(180s), 0) << direct.log();
    EXPECT_EQ(again.wait_or_kill(180s), 0) << again.log();
  }
  phase_s["direct replays"] = seconds_since(t_direct);
  const std::set<std::string> direct = raised_in_replay_output(dir.file("direct.out"));
  const std::set<std::string> from_recording = raised_in_replay_output(dir.file("recorded.out"));

  std::map<std::string, json> first_events;
  for (const auto& [id, e] : events)
    if (e.value("active", false)) first_events.emplace(alarm_name(e), e);
  expect_exactly(name + " through the broker", via_broker, expect, first_events, log_start_s);
  expect_exactly(name + " direct replay", direct, expect);
  expect_exactly(name + " replay of the recording", from_recording, expect);
  std::string only_via_broker;  // the first event of each alarm raised through the broker only
  for (const auto& [id, e] : events)
    if (e.value("active", false) && e.value("t", 0.0) <= cut_s && !direct.count(alarm_name(e)) &&
        only_via_broker.find(alarm_name(e)) == std::string::npos)
      only_via_broker += "\n  " + e.dump();
  EXPECT_EQ(via_broker, direct) << "through the broker: " << join(via_broker) << "\ndirect: " << join(direct)
                                << "\nonly through the broker:" << only_via_broker;
  EXPECT_EQ(from_recording, direct) << "recorded: " << join(from_recording) << "\ndirect: " << join(direct);

  if (name == "paper-fault") {
    for (const char* a : {"collision/catenary-3-4", "deflection/sheave-2", "deflection/sheave-3", "deflection/sheave-4"})
      EXPECT_TRUE(via_broker.count(a)) << "not raised through the broker: " << a;
  }
  if (name == "repaired" || name == "repaired-loaded") {
    EXPECT_TRUE(via_broker.empty()) << join(via_broker);
  }

  std::cout << "[ e2e      ] " << name << " at x" << speed << ": " << lines << " messages; raised "
            << join(via_broker) << "; after the end (left out): " << join(after_end) << "\n";
  for (const auto& [phase, s] : phase_s) std::cout << "[ e2e      ]   " << phase << ": " << s << " s\n";
  std::cout << "[ e2e      ]   total: " << seconds_since(t_start) << " s" << std::endl;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, BundledScenarioThroughBroker,
                         ::testing::Values("paper-fault", "paper-fault-slow", "equalizer-replaced", "repaired",
                                           "repaired-loaded", "sensor-faults"),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

}  // namespace
}  // namespace catenary::test
