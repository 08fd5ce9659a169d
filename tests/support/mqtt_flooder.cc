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
    auto* self = self_of(obj);
    std::lock_guard lock(self->mu_);
    self->connected_ = rc == 0;
    self->cv_.notify_all();
  });
  mosquitto_publish_v5_callback_set(m_, [](mosquitto*, void* obj, int, int reason, const mosquitto_property*) {
    auto* self = self_of(obj);
    (reason < 0x80 ? self->acked_ : self->refused_)++;
    std::lock_guard lock(self->mu_);
    if (self->outstanding_ > 0) --self->outstanding_;
    self->cv_.notify_all();
  });
  if (const int rc = mosquitto_connect_bind_v5(m_, "127.0.0.1", port_, 30, nullptr, nullptr);
      rc != MOSQ_ERR_SUCCESS) {
    if (error) *error = std::string("flooder connect: ") + mosquitto_strerror(rc);
    return false;
  }
  mosquitto_loop_start(m_);
  loop_started_ = true;
  {
    std::unique_lock lock(mu_);
    if (!cv_.wait_for(lock, std::chrono::seconds(5), [this] { return connected_; })) {
      if (error) *error = "flooder: no CONNACK within 5 s";
      return false;
    }
  }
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
    {
      std::unique_lock lock(mu_);
      if (!cv_.wait_for(lock, std::chrono::milliseconds(100),
                        [this] { return outstanding_ < o_.window || stop_; }))
        continue;
      if (stop_) break;
      ++outstanding_;
    }
    const FloodMessage& m = messages_[i % messages_.size()];
    const int rc = mosquitto_publish_v5(m_, nullptr, m.topic.c_str(), static_cast<int>(m.payload.size()),
                                        m.payload.data(), 1, false, nullptr);
    if (rc != MOSQ_ERR_SUCCESS) {
      std::lock_guard lock(mu_);
      --outstanding_;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    ++sent_;
    sent_bytes_ += m.payload.size();
    ++i;
  }
}

void MqttFlooder::stop() {
  if (stop_.exchange(true)) return;
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (!loop_started_) return;
  {
    std::unique_lock lock(mu_);
    cv_.wait_for(lock, std::chrono::seconds(5), [this] { return outstanding_ == 0; });
  }
  mosquitto_disconnect_v5(m_, MQTT_RC_NORMAL_DISCONNECTION, nullptr);
  mosquitto_loop_stop(m_, false);
}

}  // namespace catenary::test
