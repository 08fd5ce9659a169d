// MqttClient's public methods: the lifecycle, publish() and the inbox, the counters. The
// network thread is in network_thread.cc, the callbacks in callbacks.cc.
#include "catenary/mqtt/client.h"

#include <mqtt_protocol.h>

#include <cerrno>

#include "client_impl.h"

namespace catenary::mqtt {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

MqttClient::MqttClient(Options options, Handlers handlers, std::shared_ptr<spdlog::logger> logger)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(handlers), std::move(logger))) {}

MqttClient::~MqttClient() {
  stop();
  if (impl_->m != nullptr) mosquitto_destroy(impl_->m);
}

bool MqttClient::start(std::string* error) {
  std::lock_guard lock(impl_->lifecycle_mu);
  if (impl_->started) {
    if (error) *error = "start: the client was started already";
    return false;
  }
  impl_->started = true;
  if (!impl_->opts.validate(error)) return false;
  if (!impl_->setup_handle(error)) return false;
  impl_->running = true;
  impl_->thread = std::thread([impl = impl_.get()] { impl->run(); });
  return true;
}

void MqttClient::stop() {
  std::lock_guard lock(impl_->lifecycle_mu);
  if (!impl_->started || impl_->stopped) return;
  impl_->running = false;
  {
    std::lock_guard wake(impl_->wake_mu);
    impl_->stop_requested = true;
  }
  impl_->wake_cv.notify_all();
  if (!impl_->thread.joinable()) return;
  if (impl_->thread.get_id() == std::this_thread::get_id()) {
    // Called from a handler: the thread ends after this iteration; joined by the destructor.
    impl_->logger->error("MQTT: stop() called on the network thread; see Handlers");
    return;
  }
  impl_->thread.join();
  impl_->stopped = true;
}

PublishResult MqttClient::publish(std::string_view topic, std::string_view payload, int qos,
                                  bool retain) {
  PublishResult r;
  auto reject = [&](std::string why) {
    r.status = PublishResult::Status::kRejected;
    r.error = std::move(why);
    return r;
  };
  if (!impl_->running.load()) return reject("the client is not running");
  if (qos < 0 || qos > 2) return reject("qos must be 0, 1 or 2, found " + std::to_string(qos));
  if (topic.empty() || mosquitto_pub_topic_check2(topic.data(), topic.size()) != MOSQ_ERR_SUCCESS)
    return reject("invalid topic \"" + std::string(topic) + "\" (empty, or with + or #)");
  if (payload.size() > static_cast<std::size_t>(MQTT_MAX_PAYLOAD))
    return reject("payload of " + std::to_string(payload.size()) + " bytes is over the MQTT limit");
  const std::string t(topic);
  int mid = 0;
  errno = 0;
  const int rc = mosquitto_publish_v5(impl_->m, &mid, t.c_str(), static_cast<int>(payload.size()),
                                      payload.data(), qos, retain, nullptr);
  const int err = errno;
  // The library's own wakeup (its socket pair) is not in own_loop()'s poll.
  if (rc == MOSQ_ERR_SUCCESS && impl_->own_loop_used()) {
    if (impl_->wakeup_batches.load() == 0) {
      impl_->wake_fd.wake();
    } else {
      impl_->wakeup_pending = true;
      // The last batch may have ended between the check above and the store: then its end
      // did not see this publish, and the wakeup is this thread's to give.
      if (impl_->wakeup_batches.load() == 0 && impl_->wakeup_pending.exchange(false)) impl_->wake_fd.wake();
    }
  }
  if (rc == MOSQ_ERR_SUCCESS || (rc == MOSQ_ERR_NO_CONN && qos > 0)) {
    // NO_CONN with QoS>0: the message is already in the library's queue and is sent after
    // the reconnect. Publishing it again would make a duplicate.
    r.status = rc == MOSQ_ERR_SUCCESS && impl_->connected.load() ? PublishResult::Status::kSent
                                                                : PublishResult::Status::kQueued;
    r.mid = mid;
    impl_->counters.messages_out++;
    return r;
  }
  if (rc == MOSQ_ERR_NO_CONN) return reject("not connected (QoS 0 messages are not queued)");
  return reject(detail::mosq_error_text(rc, err));
}

MqttClient::WakeupBatch::WakeupBatch(MqttClient& client) : client_(client) { ++client_.impl_->wakeup_batches; }

MqttClient::WakeupBatch::~WakeupBatch() {
  if (--client_.impl_->wakeup_batches == 0 && client_.impl_->wakeup_pending.exchange(false))
    client_.impl_->wake_fd.wake();
}

std::optional<Message> MqttClient::pop_message(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->inbox_mu);
  // No wait at all for a zero timeout: waiting on the condition variable, even for nothing,
  // is a futex call, and the daemon ends every batch on an empty inbox.
  if (timeout <= std::chrono::milliseconds(0) ? impl_->inbox.empty()
                                              : !impl_->inbox_cv.wait_for(lock, timeout, [&] { return !impl_->inbox.empty(); }))
    return std::nullopt;
  Message m = std::move(impl_->inbox.front());
  impl_->inbox.pop_front();
  impl_->inbox_bytes -= m.topic.size() + m.payload.size();
  return m;
}

bool MqttClient::wait_batch(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(impl_->inbox_mu);
  impl_->batch_waiting = true;
  impl_->inbox_cv.wait_until(lock, deadline, [&] {
    return impl_->urgent_arrived || impl_->inbox.size() >= impl_->opts.batch_wake_messages;
  });
  impl_->batch_waiting = false;
  impl_->urgent_arrived = false;
  return !impl_->inbox.empty();
}

bool MqttClient::connected() const { return impl_->connected.load(); }

std::uint64_t MqttClient::progress() const { return impl_->progress.value(Clock::now()); }

std::chrono::steady_clock::time_point MqttClient::last_progress() const {
  return impl_->progress.last(Clock::now());
}

Stats MqttClient::stats() const {
  const auto& c = impl_->counters;
  Stats s;
  s.connect_attempts = c.connect_attempts;
  s.connects = c.connects;
  s.connect_failures = c.connect_failures;
  s.disconnects = c.disconnects;
  s.messages_in = c.messages_in;
  s.messages_out = c.messages_out;
  s.delivered = c.delivered;
  s.publish_failures = c.publish_failures;
  s.dropped_oversize = c.dropped_oversize;
  s.dropped_inbox_full = c.dropped_inbox_full;
  s.subscriptions_refused = c.subscriptions_refused;
  s.attempts_in_outage = impl_->attempts_in_outage;
  if (const Clock::rep next = impl_->next_attempt; next != Impl::kNoAttempt)
    s.next_attempt = Clock::time_point(Clock::duration(next));
  return s;
}

const Options& MqttClient::options() const { return impl_->opts; }

}  // namespace catenary::mqtt
