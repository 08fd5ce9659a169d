// Support for the fault and security tests: catenaryd as a child process, a SCADA-like
// subscriber (tests/support's TestObserver with a persistent session, optionally a receive
// maximum and a delay per message), a command feeder that keeps alarm transitions coming, and
// the checks on the event stream. Independent of the code under test (no catenary::mqtt here).
#pragma once

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "mosquitto_broker.h"
#include "paper_daemon_config.h"
#include "text_file.h"

namespace catenary::test::faults {

using namespace std::chrono_literals;
using nlohmann::json;

inline constexpr const char* kDaemon = CATENARYD_BINARY;
inline constexpr auto kWait = 10s;
// The paper's hoist has 44 alarms (4 ropes, with daemon/commands, daemon/storage and
// daemon/predictor); its 16 sensor alarms fire after the grace period because no sensor data
// comes.
inline constexpr std::size_t kAlarmCount = 44;

inline json parse(const std::string& s) { return json::parse(s, nullptr, false); }

inline std::string unique_prefix() {
  static int n = 0;
  return "fault/p" + std::to_string(getpid()) + "x" + std::to_string(++n);
}

// The 16 sensor alarms of the paper's hoist (4 ropes).
inline std::vector<std::string> sensor_alarms() {
  std::vector<std::string> out;
  for (int k = 1; k <= 4; ++k) {
    out.push_back("sensor/sheave-" + std::to_string(k) + "-deflection");
    out.push_back("sensor/cylinder-" + std::to_string(k) + "-pressure");
    out.push_back("sensor/catenary-" + std::to_string(k) + "-transverse");
  }
  for (const char* c : {"drum-deflection", "winder-speed", "winder-position", "winder-payload"})
    out.push_back(std::string("sensor/") + c);
  return out;
}

// The paper's hoist against the test broker (tests/support/paper_daemon_config.h).
inline json daemon_config(int port, const std::string& prefix, const std::string& state_dir) {
  return paper_daemon_config(port, prefix, state_dir, "catenaryd-" + prefix.substr(6));
}

// Runs a program with a bound (tests/support/child_process.h): its exit status, or -1 when
// killed by a signal, -2 when it had to be killed after `timeout`, -3 when it could not be
// started. stdout and stderr go to files of their own, started empty.
inline int run_bounded(const std::vector<std::string>& argv, const std::string& out_file,
                       const std::string& err_file, std::chrono::milliseconds timeout) {
  return test::run_bounded(argv, ChildProcess::Output{out_file, err_file, true}, timeout);
}

// catenaryd as a child process (tests/support/child_process.h), output appended to `log`.
class DaemonProcess : public ChildProcess {
 public:
  DaemonProcess(std::vector<std::string> args, std::string log)
      : ChildProcess(command_line(kDaemon, std::move(args)), std::move(log)) {}
};

inline ObserverAuth user_auth(const std::string& user, const std::string& password) {
  ObserverAuth a;
  a.username = user;
  a.password = password;
  return a;
}

// The SCADA side: a persistent session on <prefix>/event/alarm (fixed client id, clean start
// false, session expiry), reopened by the test after an outage; keeps every event it got
// across its connections.
class Scada {
 public:
  Scada(int port, std::string prefix, ObserverAuth auth = {}, int receive_maximum = 0,
        std::chrono::milliseconds per_message = 0ms)
      : port_(port), prefix_(std::move(prefix)) {
    o_.client_id = "scada-" + prefix_.substr(6);
    o_.clean_start = false;
    o_.session_expiry_s = 600;
    o_.receive_maximum = receive_maximum;
    o_.per_message = per_message;
    o_.subscribe = {prefix_ + "/event/alarm"};
    o_.auth = std::move(auth);
  }
  ~Scada() { disconnect(); }
  bool connect(std::chrono::milliseconds timeout = kWait) {
    disconnect();
    peer_ = std::make_unique<TestObserver>(port_, o_);
    return peer_->wait_ready(timeout);
  }
  // Reconnects until the broker takes the connection (after a restart).
  bool reconnect(std::chrono::milliseconds timeout = kWait) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline)
      if (connect(1s)) return true;
    return false;
  }
  void disconnect() {
    if (!peer_) return;
    peer_->close();
    for (auto& m : peer_->received()) earlier_.push_back(m);
    peer_.reset();
  }
  bool connected() const { return peer_ && peer_->connected(); }
  bool session_present() const { return peer_ && peer_->session_present(); }
  std::vector<json> events() const {
    std::vector<json> out;
    auto add = [&](const TestObserver::Received& m) {
      if (m.topic == prefix_ + "/event/alarm") out.push_back(parse(m.payload));
    };
    for (const auto& m : earlier_) add(m);
    if (peer_)
      for (const auto& m : peer_->received()) add(m);
    return out;
  }
  std::set<std::uint64_t> ids() const {
    std::set<std::uint64_t> s;
    for (const json& j : events())
      if (j.is_object() && j.contains("id") && j["id"].is_number_unsigned()) s.insert(j["id"].get<std::uint64_t>());
    return s;
  }

 private:
  int port_;
  std::string prefix_;
  ObserverOptions o_;
  std::unique_ptr<TestObserver> peer_;
  std::vector<TestObserver::Received> earlier_;
};

// Keeps alarm transitions coming: shelves the sensor alarms in turn for `shelf_s`, one command
// every `period`; each shelf gives two transitions (shelve, then expiry inside the daemon,
// which happens even while the broker is away). Reconnects by itself after an outage.
class Feeder {
 public:
  Feeder(int port, std::string prefix, ObserverAuth auth = {}, std::chrono::milliseconds period = 100ms,
         double shelf_s = 1.0)
      : port_(port), prefix_(std::move(prefix)), auth_(std::move(auth)), period_(period), shelf_s_(shelf_s) {
    thread_ = std::thread([this] { run(); });
  }
  ~Feeder() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void pause(bool p) { paused_ = p; }
  std::size_t accepted() const { return accepted_; }

 private:
  void run() {
    const auto alarms = sensor_alarms();
    std::size_t i = 0;
    std::unique_ptr<TestObserver> peer;
    static std::atomic<int> n{0};
    while (!stop_) {
      std::this_thread::sleep_for(period_);
      if (paused_) continue;
      if (!peer || !peer->connected()) {
        ObserverOptions o;
        o.client_id = "feeder-" + prefix_.substr(6) + "-" + std::to_string(++n);
        o.auth = auth_;
        peer = std::make_unique<TestObserver>(port_, o);
        if (!peer->connected(500ms)) {
          peer.reset();
          continue;
        }
      }
      const json cmd = {{"alarm", alarms[i++ % alarms.size()]}, {"duration_s", shelf_s_}, {"by", "feeder"}};
      if (peer->publish(prefix_ + "/cmd/alarm/shelve", cmd.dump(), 1, false, 1s) == 0) ++accepted_;
    }
  }

  int port_;
  std::string prefix_;
  ObserverAuth auth_;
  std::chrono::milliseconds period_;
  double shelf_s_;
  std::atomic<bool> stop_{false}, paused_{false};
  std::atomic<std::size_t> accepted_{0};
  std::thread thread_;
};

// The retained alarm states now: topic -> payload (all kAlarmCount of them, or what came).
inline std::map<std::string, json> retained_states(int port, const std::string& prefix,
                                                   const ObserverAuth& auth = {}) {
  static std::atomic<int> n{0};
  ObserverOptions o;
  o.client_id = "states-" + prefix.substr(6) + "-" + std::to_string(++n);
  o.subscribe = {prefix + "/alarm/#"};
  o.auth = auth;
  TestObserver peer(port, o);
  std::map<std::string, json> out;
  if (!peer.wait_ready(kWait)) return out;
  eventually([&] { return peer.received().size() >= kAlarmCount; }, kWait);
  std::this_thread::sleep_for(100ms);
  for (const auto& m : peer.received()) out[m.topic] = parse(m.payload);
  return out;
}

// The first message on `topic` within `timeout` - the retained one, or a live one published
// meanwhile (unlike retained_payload(), which takes only a retained message) - or nullopt.
inline std::optional<std::string> retained(int port, const std::string& topic, std::chrono::milliseconds timeout,
                                           const ObserverAuth& auth = {}) {
  static std::atomic<int> n{0};
  ObserverOptions o;
  o.client_id = "retained-" + std::to_string(getpid()) + "-" + std::to_string(++n);
  o.subscribe = {topic};
  o.auth = auth;
  TestObserver peer(port, o);
  if (!peer.wait_ready(timeout)) return std::nullopt;
  const auto m = peer.wait_for_topic(topic, timeout);
  if (!m) return std::nullopt;
  return m->payload;
}

inline std::uint64_t max_event_id(const std::map<std::string, json>& states) {
  std::uint64_t max_id = 0;
  for (const auto& [topic, j] : states)
    if (j.is_object()) max_id = std::max(max_id, j.value("event_id", std::uint64_t{0}));
  return max_id;
}

// The checks every fault test makes once the stream is quiet: every id from 1 to the
// largest id in the retained states arrived at least once; duplicates carry the same
// transition; no transition was published twice under different ids; and each retained
// state names the last transition of its alarm.
inline void expect_complete_stream(const Scada& scada, const std::map<std::string, json>& states,
                                   const std::string& prefix, std::uint64_t min_events, const std::string& context) {
  const std::uint64_t max_id = max_event_id(states);
  ASSERT_EQ(states.size(), kAlarmCount) << context;
  ASSERT_GE(max_id, min_events) << context;
  std::map<std::uint64_t, json> by_id;
  std::map<std::string, std::uint64_t> by_content;
  std::map<std::string, std::uint64_t> last_per_topic;
  std::size_t duplicates = 0;
  for (const json& e : scada.events()) {
    ASSERT_TRUE(e.is_object() && e.contains("id")) << e.dump();
    const auto id = e["id"].get<std::uint64_t>();
    const auto [it, inserted] = by_id.emplace(id, e);
    if (!inserted) {
      ++duplicates;
      EXPECT_EQ(it->second, e) << "id " << id << " names two different transitions";
      continue;
    }
    json content = e;
    content.erase("id");
    const auto [c, fresh] = by_content.emplace(content.dump(), id);
    EXPECT_TRUE(fresh) << "one transition under two ids: " << c->second << " and " << id << ": " << e.dump();
    auto& last = last_per_topic[prefix + "/" + e.value("topic", "")];
    last = std::max(last, id);
  }
  std::vector<std::uint64_t> missing;
  for (std::uint64_t id = 1; id <= max_id; ++id)
    if (!by_id.count(id)) missing.push_back(id);
  std::string m;
  for (std::size_t i = 0; i < missing.size() && i < 20; ++i) m += std::to_string(missing[i]) + " ";
  EXPECT_TRUE(missing.empty()) << context << ": " << missing.size() << " of " << max_id
                               << " ids missing, e.g. " << m;
  for (const auto& [topic, j] : states) {
    const auto id = j.value("event_id", std::uint64_t{0});
    if (id == 0) continue;
    EXPECT_EQ(last_per_topic[topic], id) << topic << ": the retained state is not the last transition seen";
  }
  std::cout << "[ stream   ] " << context << ": ids 1.." << max_id << ", " << missing.size() << " missing, "
            << duplicates << " duplicates\n";
}

}  // namespace catenary::test::faults
