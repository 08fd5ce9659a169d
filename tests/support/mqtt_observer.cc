#include "mqtt_observer.h"

#include <mosquitto.h>
#include <mqtt_protocol.h>
#include <unistd.h>

#include <atomic>
#include <thread>

namespace catenary::test {

namespace {

void ensure_lib() {
  static const int once = mosquitto_lib_init();
  (void)once;
}

TestObserver* self_of(void* obj) { return static_cast<TestObserver*>(obj); }

}  // namespace

ObserverOptions observer(const std::string& client_id, const std::string& username,
                         const std::string& password) {
  ObserverOptions o;
  o.client_id = client_id;
  o.auth.username = username;
  o.auth.password = password;
  return o;
}

TestObserver::TestObserver(int port, std::string client_id, ObserverAuth auth)
    : TestObserver(port, [&] {
        ObserverOptions o;
        o.client_id = std::move(client_id);
        o.auth = std::move(auth);
        o.keepalive_s = 10;
        return o;
      }()) {}

TestObserver::TestObserver(int port, ObserverOptions options) : o_(std::move(options)) {
  ensure_lib();
  m_ = mosquitto_new(o_.client_id.c_str(), o_.clean_start, this);
  mosquitto_int_option(m_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  const ObserverAuth& a = o_.auth;
  if (!a.username.empty()) mosquitto_username_pw_set(m_, a.username.c_str(), a.password.c_str());
  if (!a.ca_file.empty())
    mosquitto_tls_set(m_, a.ca_file.c_str(), nullptr, a.cert_file.empty() ? nullptr : a.cert_file.c_str(),
                      a.key_file.empty() ? nullptr : a.key_file.c_str(), nullptr);
  mosquitto_connect_v5_callback_set(m_, [](mosquitto* m, void* obj, int rc, int flags, const mosquitto_property*) {
    auto* self = self_of(obj);
    const bool session_present = (flags & 1) != 0;
    if (rc == 0 && !session_present)
      for (const auto& f : self->o_.subscribe) mosquitto_subscribe_v5(m, nullptr, f.c_str(), 1, 0, nullptr);
    std::lock_guard lock(self->mu_);
    self->connack_rc_ = rc;
    self->connected_ = rc == 0;
    self->session_present_ = session_present;
    self->cv_.notify_all();
  });
  mosquitto_disconnect_v5_callback_set(m_, [](mosquitto*, void* obj, int, const mosquitto_property*) {
    auto* self = self_of(obj);
    std::lock_guard lock(self->mu_);
    self->connected_ = false;
    self->cv_.notify_all();
  });
  mosquitto_subscribe_v5_callback_set(
      m_, [](mosquitto*, void* obj, int mid, int count, const int* reasons, const mosquitto_property*) {
        auto* self = self_of(obj);
        std::lock_guard lock(self->mu_);
        ++self->subacks_;
        self->suback_reasons_[mid] = count > 0 ? reasons[0] : -1;
        self->cv_.notify_all();
      });
  mosquitto_publish_v5_callback_set(m_, [](mosquitto*, void* obj, int mid, int reason, const mosquitto_property*) {
    auto* self = self_of(obj);
    std::lock_guard lock(self->mu_);
    self->pub_reasons_[mid] = reason;
    self->cv_.notify_all();
  });
  mosquitto_message_v5_callback_set(
      m_, [](mosquitto*, void* obj, const mosquitto_message* msg, const mosquitto_property*) {
        auto* self = self_of(obj);
        if (self->o_.per_message.count() > 0) std::this_thread::sleep_for(self->o_.per_message);
        std::lock_guard lock(self->mu_);
        self->received_.push_back(
            {msg->topic, std::string(static_cast<const char*>(msg->payload), static_cast<std::size_t>(msg->payloadlen)),
             msg->qos, msg->retain});
        self->cv_.notify_all();
      });
  mosquitto_property* props = nullptr;
  if (o_.session_expiry_s > 0)
    mosquitto_property_add_int32(&props, MQTT_PROP_SESSION_EXPIRY_INTERVAL, o_.session_expiry_s);
  if (o_.receive_maximum > 0)
    mosquitto_property_add_int16(&props, MQTT_PROP_RECEIVE_MAXIMUM, static_cast<std::uint16_t>(o_.receive_maximum));
  // A blocking TCP connect on loopback (refused at once when the broker is down); the CONNACK
  // comes on the loop thread.
  mosquitto_connect_bind_v5(m_, "127.0.0.1", port, o_.keepalive_s, nullptr, props);
  mosquitto_property_free_all(&props);
  mosquitto_loop_start(m_);
}

TestObserver::~TestObserver() { close(); }

void TestObserver::close() {
  if (!m_) return;
  mosquitto_disconnect(m_);
  mosquitto_loop_stop(m_, false);
  mosquitto_destroy(m_);
  m_ = nullptr;
  std::lock_guard lock(mu_);
  connected_ = false;
}

bool TestObserver::connected() const {
  std::lock_guard lock(mu_);
  return connected_;
}

bool TestObserver::connected(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, timeout, [&] { return connected_; });
}

std::optional<int> TestObserver::connack() const {
  std::lock_guard lock(mu_);
  return connack_rc_;
}

bool TestObserver::session_present() const {
  std::lock_guard lock(mu_);
  return session_present_;
}

bool TestObserver::wait_ready(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, timeout,
                      [&] { return connected_ && (session_present_ || subacks_ >= o_.subscribe.size()); });
}

bool TestObserver::subscribe(const std::string& filter, int qos) {
  if (!m_ || !connected(std::chrono::seconds(5))) return false;
  int mid = 0;
  if (mosquitto_subscribe_v5(m_, &mid, filter.c_str(), qos, 0, nullptr) != MOSQ_ERR_SUCCESS) return false;
  std::unique_lock lock(mu_);
  if (!cv_.wait_for(lock, std::chrono::seconds(5), [&] { return suback_reasons_.count(mid) > 0; })) return false;
  return suback_reasons_[mid] >= 0 && suback_reasons_[mid] < 0x80;
}

int TestObserver::publish(const std::string& topic, const std::string& payload, int qos, bool retain,
                          std::chrono::milliseconds timeout) {
  if (!m_ || !connected(timeout)) return -1;
  int mid = 0;
  if (mosquitto_publish_v5(m_, &mid, topic.c_str(), static_cast<int>(payload.size()), payload.data(), qos, retain,
                           nullptr) != MOSQ_ERR_SUCCESS)
    return -1;
  if (qos == 0) return 0;
  std::unique_lock lock(mu_);
  if (!cv_.wait_for(lock, timeout, [&] { return pub_reasons_.count(mid) > 0; })) return -1;
  return pub_reasons_[mid];
}

std::optional<TestObserver::Received> TestObserver::wait_for(const std::function<bool(const Received&)>& pred,
                                                             std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  std::optional<Received> found;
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

std::optional<TestObserver::Received> TestObserver::wait_for_topic(const std::string& topic,
                                                                   std::chrono::milliseconds timeout) {
  return wait_for([&](const Received& r) { return r.topic == topic; }, timeout);
}

std::vector<TestObserver::Received> TestObserver::received() const {
  std::lock_guard lock(mu_);
  return received_;
}

std::size_t TestObserver::count(const std::string& topic) const {
  std::lock_guard lock(mu_);
  std::size_t n = 0;
  for (const auto& r : received_) n += r.topic == topic ? 1 : 0;
  return n;
}

std::optional<std::string> retained_payload(int port, const std::string& topic, std::chrono::milliseconds timeout,
                                            const ObserverAuth& auth) {
  static std::atomic<int> counter{0};
  TestObserver o(port, "retained-probe-" + std::to_string(getpid()) + "-" + std::to_string(++counter), auth);
  if (!o.subscribe(topic, 1)) return std::nullopt;
  auto r = o.wait_for([&](const TestObserver::Received& m) { return m.topic == topic && m.retain; }, timeout);
  if (!r) return std::nullopt;
  return r->payload;
}

}  // namespace catenary::test
