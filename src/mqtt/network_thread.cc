// The network thread: the loop over libmosquitto, the attempts and their failures, the clean
// shutdown. The phases and the backoff are kept by detail::Connection (connection.h).
#include <mqtt_protocol.h>

#include <cerrno>

#include "client_impl.h"
#include "tcp_probe.h"

namespace catenary::mqtt {

namespace {
// How long stop() waits for the DISCONNECT to be written.
constexpr auto kDisconnectFlush = std::chrono::milliseconds(500);
}  // namespace

// Phases: kIdle (backing off, no socket), kConnecting (an attempt is under way: TCP/TLS/CONNECT
// sent, no CONNACK yet), kConnected. Every library error, of any kind (TLS, EPROTO, DNS,
// keepalive, refused), takes the same path: back to kIdle with a capped backoff, then
// mosquitto_reconnect_async(). This is what loop_forever() does not do.
void MqttClient::Impl::run() {
  const auto loop_timeout = std::chrono::milliseconds(opts.loop_timeout_ms);

  while (!stop_requested.load()) {
    const auto now = Clock::now();
    if (conn.phase() == Phase::kIdle) {
      if (conn.attempt_due(now)) {
        std::string why;
        refused_reason = -1;
        take_lib_error();
        conn.begin_attempt(now);
        if (begin_attempt(&why)) {
          // The CONNACK wait starts once the library call returned (the first one includes
          // the bounded probe).
          conn.attempt_handed_over(Clock::now());
        } else if (!stop_requested.load()) {
          failed(why);
        }
      } else {
        std::unique_lock lock(wake_mu);
        wake_cv.wait_until(lock, std::min(conn.next_attempt(), now + loop_timeout),
                           [this] { return stop_requested.load(); });
      }
    } else {
      errno = 0;
      const int rc = mosquitto_loop(m, opts.loop_timeout_ms, 1);
      const int err = errno;
      const int refused = refused_reason.load();
      if (refused >= 0) {
        failed("the broker refused the connection: " +
               std::string(mosquitto_reason_string(refused)) + " (reason " +
               std::to_string(refused) + ")");
      } else if (rc != MOSQ_ERR_SUCCESS) {
        failed(describe(rc, err));
      } else if (conn.phase() == Phase::kConnecting) {
        std::string dead;
        if (connected.load()) {
          conn.established();
        } else if (!(dead = detail::dead_socket_reason(mosquitto_socket(m))).empty()) {
          failed(dead);
        } else if (conn.attempt_timed_out(Clock::now())) {
          const std::string lib = take_lib_error();
          failed("no CONNACK within connect_timeout_s " + std::to_string(opts.connect_timeout_s) +
                 " s" + (lib.empty() ? std::string() : " (" + lib + ")"));
        }
      } else if (!connected.load()) {
        const int reason = disconnect_reason.load();
        failed("the broker closed the connection: " +
               std::string(mosquitto_reason_string(reason)) + " (reason " +
               std::to_string(reason) + ")");
      }
    }
    bump_progress();
  }
  shutdown(conn.phase());
  bump_progress();
}

bool MqttClient::Impl::begin_attempt(std::string* why) {
  counters.connect_attempts++;
  int rc;
  errno = 0;
  if (!connect_called) {
    // mosquitto_connect_bind_v5 is the only call that takes CONNECT properties (the session
    // expiry); the library keeps them for every later reconnect (checked on 2.0.11 by the
    // persistent-session test). It blocks in the TCP connect, which to a silent host lasts
    // minutes: a bounded, stop-aware probe first makes sure the host answers.
    if (!detail::tcp_probe(opts.host, opts.port, std::chrono::seconds(opts.connect_timeout_s),
                           std::chrono::milliseconds(opts.loop_timeout_ms), stop_requested,
                           [this] { bump_progress(); }, why))
      return false;
    mosquitto_property* props = nullptr;
    if (opts.session_expiry_s > 0)
      mosquitto_property_add_int32(&props, MQTT_PROP_SESSION_EXPIRY_INTERVAL,
                                   opts.session_expiry_s);
    rc = mosquitto_connect_bind_v5(m, opts.host.c_str(), opts.port, opts.keepalive_s, nullptr,
                                   props);
    const int err = errno;
    mosquitto_property_free_all(&props);
    connect_called = true;
    if (rc != MOSQ_ERR_SUCCESS) {
      *why = describe(rc, err);
      return false;
    }
    return true;
  }
  rc = mosquitto_reconnect_async(m);
  if (rc != MOSQ_ERR_SUCCESS) {
    *why = describe(rc, errno);
    return false;
  }
  return true;
}

void MqttClient::Impl::failed(const std::string& why) {
  const detail::Connection::Failure f = conn.fail(Clock::now());
  connected = false;
  if (f.was_connected) {
    counters.disconnects++;
    rate_limited.log(*logger, spdlog::level::warn, "lost: " + why,
                     fmt::format("MQTT {}: connection lost: {}; reconnecting in {:.1f} s",
                                 endpoint, why, f.delay_s));
    if (handlers.on_disconnected) handlers.on_disconnected(disconnect_reason.load());
  } else {
    counters.connect_failures++;
    rate_limited.log(*logger, spdlog::level::warn, "connect: " + why,
                     fmt::format("MQTT {}: cannot connect: {}; retrying in {:.1f} s", endpoint,
                                 why, f.delay_s));
  }
}

// On the network thread, after the loop: the "offline" status, then a clean DISCONNECT.
void MqttClient::Impl::shutdown(Phase phase) {
  if (phase == Phase::kConnected && connected.load()) {
    if (opts.will) {
      offline_done = offline_acked = false;
      const int rc = mosquitto_publish_v5(m, &offline_mid, opts.will->topic.c_str(),
                                          static_cast<int>(opts.will->payload.size()),
                                          opts.will->payload.data(), opts.will->qos,
                                          opts.will->retain, nullptr);
      if (rc == MOSQ_ERR_SUCCESS) {
        internal_mids.insert(offline_mid);
        const auto deadline = Clock::now() + std::chrono::milliseconds(opts.stop_timeout_ms);
        while (!offline_done && connected.load() && Clock::now() < deadline) {
          if (mosquitto_loop(m, 50, 1) != MOSQ_ERR_SUCCESS) break;
        }
      }
      if (!offline_acked)
        logger->warn("MQTT {}: the offline status was not acknowledged within {} ms; asking "
                     "the broker to publish the will instead",
                     endpoint, opts.stop_timeout_ms);
    }
    if (connected.load()) {
      // Normal disconnection keeps the will unpublished, unless our own "offline" failed.
      const int reason = opts.will && !offline_acked ? MQTT_RC_DISCONNECT_WITH_WILL_MSG
                                                     : MQTT_RC_NORMAL_DISCONNECTION;
      if (mosquitto_disconnect_v5(m, reason, nullptr) == MOSQ_ERR_SUCCESS) {
        const auto deadline = Clock::now() + kDisconnectFlush;
        while (mosquitto_socket(m) != -1 && Clock::now() < deadline) {
          if (mosquitto_loop(m, 50, 1) != MOSQ_ERR_SUCCESS) break;
        }
      }
    }
    logger->info("MQTT {}: disconnected", endpoint);
  }
  connected = false;
}

}  // namespace catenary::mqtt
