// Support for the fault and security tests: catenaryd as a child process, a SCADA-like
// subscriber on plain libmosquitto (persistent session, optional receive maximum and a delay
// per message), a command feeder that keeps alarm transitions coming, and the checks on the
// event stream. Independent of the code under test (no catenary::mqtt here).
#pragma once

#include <mosquitto.h>
#include <mqtt_protocol.h>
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
// The paper's hoist has 41 alarms (4 ropes); its 16 sensor alarms fire after the grace period
// because no sensor data comes.
inline constexpr std::size_t kAlarmCount = 41;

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

inline void lib_init() {
  static const int once = [] { return mosquitto_lib_init(); }();
  (void)once;
}

// An MQTT 5 client on plain libmosquitto (loop_start). It does not reconnect: the tests make
// a new one (same client id, clean start false: the session resumes) after an outage, as a
// SCADA client would after its connection broke.
struct ClientOptions {
  std::string client_id;
  bool clean_start = true;
  std::uint32_t session_expiry_s = 0;
  int receive_maximum = 0;                 // 0: the default (65535)
  std::chrono::milliseconds per_message{0};  // sleep in on_message: a slow reader
  std::vector<std::string> subscribe;      // subscribed on connect when no session is present
  ObserverAuth auth;
  int keepalive_s = 30;
};

inline ClientOptions client(const std::string& id, const std::string& user = "", const std::string& password = "") {
  ClientOptions o;
  o.client_id = id;
  o.auth.username = user;
  o.auth.password = password;
  return o;
}

inline ObserverAuth user_auth(const std::string& user, const std::string& password) {
  ObserverAuth a;
  a.username = user;
  a.password = password;
  return a;
}

class MqttPeer {
 public:
  struct Message {
    std::string topic, payload;
  };
  MqttPeer(int port, ClientOptions o) : o_(std::move(o)) {
    lib_init();
    m_ = mosquitto_new(o_.client_id.c_str(), o_.clean_start, this);
    mosquitto_int_option(m_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
    if (!o_.auth.username.empty())
      mosquitto_username_pw_set(m_, o_.auth.username.c_str(), o_.auth.password.c_str());
    if (!o_.auth.ca_file.empty())
      mosquitto_tls_set(m_, o_.auth.ca_file.c_str(), nullptr,
                        o_.auth.cert_file.empty() ? nullptr : o_.auth.cert_file.c_str(),
                        o_.auth.key_file.empty() ? nullptr : o_.auth.key_file.c_str(), nullptr);
    mosquitto_connect_v5_callback_set(m_, [](mosquitto* m, void* obj, int rc, int flags, const mosquitto_property*) {
      auto* self = static_cast<MqttPeer*>(obj);
      const bool session_present = (flags & 1) != 0;
      if (rc == 0 && !session_present) {
        for (const auto& f : self->o_.subscribe) mosquitto_subscribe_v5(m, nullptr, f.c_str(), 1, 0, nullptr);
      }
      std::lock_guard lock(self->mu_);
      self->connack_rc_ = rc;
      self->connected_ = rc == 0;
      self->session_present_ = session_present;
      self->cv_.notify_all();
    });
    mosquitto_disconnect_v5_callback_set(m_, [](mosquitto*, void* obj, int, const mosquitto_property*) {
      auto* self = static_cast<MqttPeer*>(obj);
      std::lock_guard lock(self->mu_);
      self->connected_ = false;
      self->cv_.notify_all();
    });
    mosquitto_subscribe_v5_callback_set(m_, [](mosquitto*, void* obj, int, int, const int*, const mosquitto_property*) {
      auto* self = static_cast<MqttPeer*>(obj);
      std::lock_guard lock(self->mu_);
      ++self->subacks_;
      self->cv_.notify_all();
    });
    mosquitto_publish_v5_callback_set(m_, [](mosquitto*, void* obj, int mid, int reason, const mosquitto_property*) {
      auto* self = static_cast<MqttPeer*>(obj);
      std::lock_guard lock(self->mu_);
      self->pub_reasons_[mid] = reason;
      self->cv_.notify_all();
    });
    mosquitto_message_v5_callback_set(m_, [](mosquitto*, void* obj, const mosquitto_message* msg, const mosquitto_property*) {
      auto* self = static_cast<MqttPeer*>(obj);
      if (self->o_.per_message.count() > 0) std::this_thread::sleep_for(self->o_.per_message);
      std::lock_guard lock(self->mu_);
      self->received_.push_back({msg->topic, std::string(static_cast<const char*>(msg->payload),
                                                         static_cast<std::size_t>(msg->payloadlen))});
      self->cv_.notify_all();
    });
    mosquitto_property* props = nullptr;
    if (o_.session_expiry_s > 0)
      mosquitto_property_add_int32(&props, MQTT_PROP_SESSION_EXPIRY_INTERVAL, o_.session_expiry_s);
    if (o_.receive_maximum > 0)
      mosquitto_property_add_int16(&props, MQTT_PROP_RECEIVE_MAXIMUM, static_cast<std::uint16_t>(o_.receive_maximum));
    // Blocking TCP connect on loopback (refused at once when the broker is down); the
    // CONNACK comes on the loop thread.
    mosquitto_connect_bind_v5(m_, "127.0.0.1", port, o_.keepalive_s, nullptr, props);
    mosquitto_property_free_all(&props);
    mosquitto_loop_start(m_);
  }
  ~MqttPeer() { close(); }
  MqttPeer(const MqttPeer&) = delete;
  MqttPeer& operator=(const MqttPeer&) = delete;

  // A clean DISCONNECT (the session stays for session_expiry_s); the messages stay readable.
  void close() {
    if (!m_) return;
    mosquitto_disconnect(m_);
    mosquitto_loop_stop(m_, false);
    mosquitto_destroy(m_);
    m_ = nullptr;
  }
  bool wait_connected(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    return cv_.wait_for(lock, timeout, [&] { return connected_; });
  }
  bool connected() const {
    std::lock_guard lock(mu_);
    return connected_;
  }
  std::optional<int> connack() const {
    std::lock_guard lock(mu_);
    return connack_rc_;
  }
  bool session_present() const {
    std::lock_guard lock(mu_);
    return session_present_;
  }
  // True once every configured subscription was acknowledged (or the session was resumed).
  bool wait_ready(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    return cv_.wait_for(lock, timeout, [&] {
      return connected_ && (session_present_ || subacks_ >= o_.subscribe.size());
    });
  }
  // Publishes; for QoS 1 waits for the PUBACK: its MQTT 5 reason code, or -1.
  int publish(const std::string& topic, const std::string& payload, int qos = 1,
              std::chrono::milliseconds timeout = 5s) {
    int mid = 0;
    if (!m_ || mosquitto_publish_v5(m_, &mid, topic.c_str(), static_cast<int>(payload.size()), payload.data(),
                                    qos, false, nullptr) != MOSQ_ERR_SUCCESS)
      return -1;
    if (qos == 0) return 0;
    std::unique_lock lock(mu_);
    if (!cv_.wait_for(lock, timeout, [&] { return pub_reasons_.count(mid) > 0; })) return -1;
    return pub_reasons_[mid];
  }
  std::vector<Message> received() const {
    std::lock_guard lock(mu_);
    return received_;
  }
  std::size_t count(const std::string& topic) const {
    std::lock_guard lock(mu_);
    return static_cast<std::size_t>(
        std::count_if(received_.begin(), received_.end(), [&](const Message& m) { return m.topic == topic; }));
  }
  std::optional<Message> wait_for(const std::function<bool(const Message&)>& pred,
                                  std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    std::optional<Message> found;
    cv_.wait_for(lock, timeout, [&] {
      for (const auto& r : received_)
        if (pred(r)) {
          found = r;
          return true;
        }
      return false;
    });
    return found;
  }

 private:
  ClientOptions o_;
  mosquitto* m_ = nullptr;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool connected_ = false;
  bool session_present_ = false;
  std::optional<int> connack_rc_;
  std::size_t subacks_ = 0;
  std::map<int, int> pub_reasons_;
  std::vector<Message> received_;
};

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
    peer_ = std::make_unique<MqttPeer>(port_, o_);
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
    auto add = [&](const MqttPeer::Message& m) {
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
  ClientOptions o_;
  std::unique_ptr<MqttPeer> peer_;
  std::vector<MqttPeer::Message> earlier_;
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
    std::unique_ptr<MqttPeer> peer;
    static std::atomic<int> n{0};
    while (!stop_) {
      std::this_thread::sleep_for(period_);
      if (paused_) continue;
      if (!peer || !peer->connected()) {
        ClientOptions o;
        o.client_id = "feeder-" + prefix_.substr(6) + "-" + std::to_string(++n);
        o.auth = auth_;
        peer = std::make_unique<MqttPeer>(port_, o);
        if (!peer->wait_connected(500ms)) {
          peer.reset();
          continue;
        }
      }
      const json cmd = {{"alarm", alarms[i++ % alarms.size()]}, {"duration_s", shelf_s_}, {"by", "feeder"}};
      if (peer->publish(prefix_ + "/cmd/alarm/shelve", cmd.dump(), 1, 1s) == 0) ++accepted_;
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
  ClientOptions o;
  o.client_id = "states-" + prefix.substr(6) + "-" + std::to_string(++n);
  o.subscribe = {prefix + "/alarm/#"};
  o.auth = auth;
  MqttPeer peer(port, o);
  std::map<std::string, json> out;
  if (!peer.wait_ready(kWait)) return out;
  eventually([&] { return peer.received().size() >= kAlarmCount; }, kWait);
  std::this_thread::sleep_for(100ms);
  for (const auto& m : peer.received()) out[m.topic] = parse(m.payload);
  return out;
}

// The retained message on `topic` now, or nullopt (a fresh MqttPeer subscribes to it).
inline std::optional<std::string> retained(int port, const std::string& topic, std::chrono::milliseconds timeout,
                                           const ObserverAuth& auth = {}) {
  static std::atomic<int> n{0};
  ClientOptions o;
  o.client_id = "retained-" + std::to_string(getpid()) + "-" + std::to_string(++n);
  o.subscribe = {topic};
  o.auth = auth;
  MqttPeer peer(port, o);
  if (!peer.wait_ready(timeout)) return std::nullopt;
  const auto m = peer.wait_for([&](const MqttPeer::Message& x) { return x.topic == topic; }, timeout);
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
