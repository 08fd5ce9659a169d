#include "mqtt_flooder.h"

#include <mosquitto.h>
#include <mqtt_protocol.h>

namespace catenary::test {

namespace {
MqttFlooder* self_of(void* obj) { return static_cast<MqttFlooder*>(obj); }
}  // namespace

MqttFlooder::MqttFlooder(int port, FloodOptions options, std::vector<FloodMessage> messages)
    : port_(port), o_(std::move(options)), messages_(std::move(messages)) {}

MqttFlooder::~MqttFlooder() {
  stop();
  if (m_) mosquitto_destroy(m_);
}

// No library thread: every call on the handle is made by one thread at a time (start(), then
// the publishing thread, then stop()), and a PUBLISH is written by the call that makes it.
// With the library's own thread each message would wake it: two context switches per message,
// which at 10 kHz cost more than the messages.
bool MqttFlooder::start(std::string* error) {
  static const int lib = mosquitto_lib_init();
  (void)lib;
  if (messages_.empty() || !(o_.rate_hz > 0) || o_.window == 0) {
    if (error) *error = "a flood needs messages, a rate > 0 and a window > 0";
    return false;
  }
  m_ = mosquitto_new(o_.client_id.c_str(), true, this);
  mosquitto_int_option(m_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  // The library sends up to this many QoS 1 messages before their PUBACK (the broker's
  // Receive Maximum may lower it); the rest of the window waits in its queue.
  mosquitto_int_option(m_, MOSQ_OPT_SEND_MAXIMUM, static_cast<int>(o_.window));
  mosquitto_connect_v5_callback_set(m_, [](mosquitto*, void* obj, int rc, int, const mosquitto_property*) {
    self_of(obj)->connected_ = rc == 0;
  });
  mosquitto_publish_v5_callback_set(m_, [](mosquitto*, void* obj, int, int reason, const mosquitto_property*) {
    auto* self = self_of(obj);
    (reason < 0x80 ? self->acked_ : self->refused_)++;
    if (self->outstanding_ > 0) --self->outstanding_;
  });
  if (const int rc = mosquitto_connect_bind_v5(m_, "127.0.0.1", port_, 30, nullptr, nullptr);
      rc != MOSQ_ERR_SUCCESS) {
    if (error) *error = std::string("flooder connect: ") + mosquitto_strerror(rc);
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!connected_ && std::chrono::steady_clock::now() < deadline)
    if (mosquitto_loop(m_, 100, 1) != MOSQ_ERR_SUCCESS) break;
  if (!connected_) {
    if (error) *error = "flooder: no CONNACK within 5 s";
    return false;
  }
  started_ = true;
  thread_ = std::thread([this] { publish_loop(); });
  return true;
}

// Message i is due at start + i / rate_hz; behind schedule (the broker slower than the rate, or
// the window full) it goes out as soon as the window allows, so the rate is never exceeded on
// average and the backlog never grows beyond the window.
void MqttFlooder::publish_loop() {
  using Clock = std::chrono::steady_clock;
  const auto begin = Clock::now();
  for (std::uint64_t i = 0; !stop_;) {
    const auto due = begin + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(static_cast<double>(i) / o_.rate_hz));
    // Sleeping per message would cost more than a message at 10 kHz: only when 1 ms ahead.
    if (due - Clock::now() > std::chrono::milliseconds(1)) std::this_thread::sleep_until(due);
    // Reads the PUBACKs that came (every 16 messages, or waiting while the window is full).
    if (outstanding_ >= o_.window || i % 16 == 0) {
      if (mosquitto_loop(m_, outstanding_ >= o_.window ? 10 : 0, 1) != MOSQ_ERR_SUCCESS) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        mosquitto_reconnect(m_);
        continue;
      }
      if (outstanding_ >= o_.window) continue;
    }
    const FloodMessage& m = messages_[i % messages_.size()];
    const int rc = mosquitto_publish_v5(m_, nullptr, m.topic.c_str(), static_cast<int>(m.payload.size()),
                                        m.payload.data(), 1, false, nullptr);
    if (rc != MOSQ_ERR_SUCCESS) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    ++outstanding_;
    ++sent_;
    sent_bytes_ += m.payload.size();
    ++i;
  }
}

void MqttFlooder::stop() {
  if (stop_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();
  if (!started_) return;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (outstanding_ > 0 && std::chrono::steady_clock::now() < deadline)
    if (mosquitto_loop(m_, 50, 1) != MOSQ_ERR_SUCCESS) break;
  mosquitto_disconnect_v5(m_, MQTT_RC_NORMAL_DISCONNECTION, nullptr);
  mosquitto_loop(m_, 50, 1);
}

}  // namespace catenary::test
