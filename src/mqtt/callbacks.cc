// What libmosquitto calls back: on the network thread, under the library's callback mutex.
// Each copies what it needs and returns; the owner's handlers run from here.
#include <mqtt_protocol.h>

#include "client_impl.h"

namespace catenary::mqtt {

namespace {

// MQTT 5 SUBSCRIBE options: the retain handling in bits 4-5 (the QoS is passed on its own).
int subscribe_options(RetainHandling h) {
  switch (h) {
    case RetainHandling::kSendIfNew: return MQTT_SUB_OPT_SEND_RETAIN_NEW;
    case RetainHandling::kDoNotSend: return MQTT_SUB_OPT_SEND_RETAIN_NEVER;
    case RetainHandling::kSendOnSubscribe: break;
  }
  return MQTT_SUB_OPT_SEND_RETAIN_ALWAYS;
}

}  // namespace

void MqttClient::Impl::on_connect(int rc, int flags) {
  if (rc != 0) {
    refused_reason = rc;
    return;
  }
  const bool session_present = (flags & 1) != 0;
  connected = true;
  conn.connack(Clock::now());
  counters.connects++;
  disconnect_reason = 0;
  logger->info("MQTT {}: connected as {} (session {})", where(), opts.client_id,
               session_present ? "resumed" : "new");
  if (opts.tls.insecure_skip_verify)
    logger->warn("MQTT {}: connected WITHOUT TLS certificate verification "
                 "(tls.insecure_skip_verify)",
                 endpoint);
  // No session at the broker (or our first connection: a resumed session from an earlier
  // run may hold other subscriptions than this configuration): subscribe to everything.
  if (!session_present || !subscribed_once) {
    pending_subscriptions.clear();
    for (const Subscription& s : opts.subscriptions) {
      int mid = 0;
      const int src = mosquitto_subscribe_v5(m, &mid, s.filter.c_str(), s.qos,
                                             subscribe_options(s.retain_handling), nullptr);
      if (src == MOSQ_ERR_SUCCESS)
        pending_subscriptions[mid] = s;
      else
        logger->error("MQTT {}: cannot subscribe to {}: {}", endpoint, s.filter,
                      mosquitto_strerror(src));
    }
    subscribed_once = true;
  }
  if (opts.will && !opts.online_payload.empty()) {
    int mid = 0;
    const int prc = mosquitto_publish_v5(m, &mid, opts.will->topic.c_str(),
                                         static_cast<int>(opts.online_payload.size()),
                                         opts.online_payload.data(), opts.will->qos,
                                         opts.will->retain, nullptr);
    if (prc == MOSQ_ERR_SUCCESS)
      internal_mids.insert(mid);
    else
      logger->error("MQTT {}: cannot publish the online status: {}", endpoint,
                    mosquitto_strerror(prc));
  }
  if (handlers.on_connected) handlers.on_connected(session_present);
}

// One SUBSCRIBE carries one filter (on_connect), so the SUBACK has one reason code.
void MqttClient::Impl::on_subscribe(int mid, int count, const int* reasons) {
  const auto it = pending_subscriptions.find(mid);
  if (it == pending_subscriptions.end()) return;
  const Subscription s = it->second;
  pending_subscriptions.erase(it);
  SubscribeResult r{s.filter, count > 0 && reasons ? reasons[0] : MQTT_RC_UNSPECIFIED};
  if (!r.granted()) {
    counters.subscriptions_refused++;
    logger->error("MQTT {}: the broker refused the subscription to {}: {} (reason {}); no "
                  "message on it will arrive",
                  where(), s.filter, mosquitto_reason_string(r.reason_code), r.reason_code);
  } else if (r.reason_code < s.qos) {
    logger->warn("MQTT {}: subscribed to {} with QoS {} (asked for {})", where(), s.filter,
                 r.reason_code, s.qos);
  } else {
    logger->debug("MQTT {}: subscribed to {} (QoS {})", where(), s.filter, r.reason_code);
  }
  if (handlers.on_subscribed) handlers.on_subscribed(r);
}

void MqttClient::Impl::on_disconnect(int rc) {
  disconnect_reason = rc;
  connected = false;
}

void MqttClient::Impl::on_publish(int mid, int reason) {
  const bool ok = reason < 0x80;
  if (internal_mids.erase(mid) > 0) {
    if (mid == offline_mid) {
      offline_done = true;
      offline_acked = ok;
    }
    if (!ok)
      logger->error("MQTT {}: the broker refused the status message: {} (reason {})", endpoint,
                    mosquitto_reason_string(reason), reason);
    return;
  }
  if (ok) {
    counters.delivered++;
  } else {
    counters.publish_failures++;
    rate_limited.log(*logger, spdlog::level::warn, "publish: " + std::to_string(reason),
                     fmt::format("MQTT {}: the broker refused message {}: {} (reason {})",
                                 endpoint, mid, mosquitto_reason_string(reason), reason));
  }
  if (handlers.on_delivered) handlers.on_delivered(mid, ok, reason);
}

void MqttClient::Impl::on_message(const mosquitto_message& msg) {
  const std::size_t size = msg.payloadlen > 0 ? static_cast<std::size_t>(msg.payloadlen) : 0;
  const char* topic = msg.topic ? msg.topic : "";
  auto drop = [&](const char* kind, std::string reason) {
    Dropped d{topic, size, std::move(reason)};
    rate_limited.log(*logger, spdlog::level::warn, std::string("drop: ") + kind,
                     fmt::format("MQTT {}: dropped a message on {}: {}", endpoint, d.topic,
                                 d.reason));
    if (handlers.on_dropped) handlers.on_dropped(d);
  };
  // The size cap comes first: an oversize payload is never copied or parsed.
  if (size > opts.max_payload_bytes) {
    counters.dropped_oversize++;
    drop("oversize", "payload of " + std::to_string(size) + " bytes exceeds max_payload_bytes " +
                         std::to_string(opts.max_payload_bytes));
    return;
  }
  Message out;
  out.topic = topic;
  out.payload.assign(static_cast<const char*>(msg.payload), size);
  out.qos = msg.qos;
  out.retain = msg.retain;
  out.received = std::chrono::system_clock::now();
  out.received_mono = std::chrono::steady_clock::now();
  if (handlers.on_message) {
    counters.messages_in++;
    handlers.on_message(std::move(out));
    return;
  }
  // Both bounds: a count for many small messages, bytes (topic and payload) for large ones.
  const std::size_t bytes = out.topic.size() + out.payload.size();
  bool urgent = false;
  for (const std::string& f : opts.urgent_filters) {
    bool match = false;
    if (mosquitto_topic_matches_sub(f.c_str(), topic, &match) == MOSQ_ERR_SUCCESS && match) {
      urgent = true;
      break;
    }
  }
  std::string full;
  bool wake = false;
  {
    std::lock_guard lock(inbox_mu);
    if (inbox.size() >= opts.inbox_capacity) {
      full = "inbox full (inbox_capacity " + std::to_string(opts.inbox_capacity) + ")";
    } else if (inbox_bytes + bytes > opts.inbox_max_bytes) {
      full = "inbox full (inbox_max_bytes " + std::to_string(opts.inbox_max_bytes) + ": " +
             std::to_string(inbox_bytes) + " bytes waiting)";
    } else {
      inbox.push_back(std::move(out));
      inbox_bytes += bytes;
      counters.messages_in++;
      // A consumer in wait_batch() is woken only for what it asked (its deadline wakes it
      // for the rest): one wakeup per batch instead of one per message.
      urgent_arrived = urgent_arrived || urgent;
      wake = !batch_waiting || urgent || inbox.size() >= opts.batch_wake_messages;
    }
  }
  // Notified outside the lock: the woken consumer does not block at once on inbox_mu.
  if (wake) inbox_cv.notify_one();
  if (full.empty()) return;
  counters.dropped_inbox_full++;
  drop("inbox", std::move(full));
}

void MqttClient::Impl::on_log(int level, const char* text) {
  // The library's debug lines (one per packet sent or received) are only copied when traced.
  if (!(level & (MOSQ_LOG_ERR | MOSQ_LOG_WARNING)) && !logger->should_log(spdlog::level::trace)) return;
  const std::string line = text ? text : "";
  if (level & MOSQ_LOG_ERR) {
    {
      std::lock_guard lock(lib_error_mu);
      last_lib_error = line;
    }
    rate_limited.log(*logger, spdlog::level::err, "lib: " + line,
                     fmt::format("MQTT {}: libmosquitto: {}", endpoint, line));
  } else if (level & MOSQ_LOG_WARNING) {
    rate_limited.log(*logger, spdlog::level::warn, "lib: " + line,
                     fmt::format("MQTT {}: libmosquitto: {}", endpoint, line));
  } else {
    logger->trace("MQTT {}: libmosquitto: {}", endpoint, line);
  }
}

}  // namespace catenary::mqtt
