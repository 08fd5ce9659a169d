// The network thread: the loop over libmosquitto, the attempts (name lookup on the resolver's
// thread, then a non-blocking connect), their failures, the outage log and the clean shutdown.
// The phases, the backoff and the outage are kept by detail::Connection (connection.h).
#include <mqtt_protocol.h>

#include <algorithm>
#include <cerrno>

#include "client_impl.h"
#include "socket_state.h"

namespace catenary::mqtt {

namespace {
// How long stop() waits for the DISCONNECT to be written.
constexpr auto kDisconnectFlush = std::chrono::milliseconds(500);

double seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}
}  // namespace

// Phases: kIdle (backing off, no socket), kResolving (the name is being looked up on the
// resolver's thread), kConnecting (TCP/TLS/CONNECT under way, no CONNACK yet), kConnected.
// Every library error, of any kind (TLS, EPROTO, DNS, keepalive, refused), takes the same
// path: back to kIdle with a capped backoff, then a new attempt. This is what loop_forever()
// does not do.
void MqttClient::Impl::run() {
  const auto loop_timeout = std::chrono::milliseconds(opts.loop_timeout_ms);
  const auto outage_interval = std::chrono::seconds(opts.outage_log_interval_s);
  bool was_stable = false;

  while (!stop_requested.load()) {
    const auto now = Clock::now();
    conn.tick(now);
    if (conn.in_outage() == was_stable) {
      was_stable = !conn.in_outage();
      // A loss after a stable connection is reported at once, not as a repeat; while the
      // connection flaps, its losses stay rate-limited.
      if (was_stable) rate_limited.forget_prefix("lost: ");
    }
    if (conn.outage_report_due(now, outage_interval)) report_outage(now);
    publish_state();
    switch (conn.phase()) {
      case Phase::kIdle:
        if (conn.attempt_due(now)) {
          begin_attempt(now);
        } else {
          std::unique_lock lock(wake_mu);
          wake_cv.wait_until(lock, std::min(conn.next_attempt(), now + loop_timeout),
                             [this] { return stop_requested.load(); });
        }
        break;
      case Phase::kResolving:
        continue_resolving();
        break;
      case Phase::kConnecting:
      case Phase::kConnected:
        loop_once();
        break;
    }
    progress.bump(Clock::now());
  }
  shutdown(conn.phase());
  progress.bump(Clock::now());
}

void MqttClient::Impl::begin_attempt(Clock::time_point now) {
  counters.connect_attempts++;
  refused_reason = -1;
  disconnect_reason = 0;
  take_lib_error();
  conn.begin_attempt(now);
  set_library_log(true);
  if (handlers.before_connect) {
    if (const std::optional<Will> w = handlers.before_connect()) {
      std::string why;
      if (!set_will(*w, &why)) logger->error("MQTT {}: the will of this connection was refused: {}", endpoint, why);
    }
  }
  // A numeric address needs no lookup; a name is looked up on the resolver's thread while
  // this one goes on iterating (a silent name server must not stop the watchdog's progress).
  if (const auto numeric = detail::numeric_address(opts.host)) {
    connect_to({*numeric});
    return;
  }
  resolver.start(opts.host, opts.port);
  continue_resolving();
}

void MqttClient::Impl::continue_resolving() {
  auto r = resolver.wait(std::chrono::milliseconds(opts.loop_timeout_ms));
  if (!r) {
    if (conn.attempt_timed_out(Clock::now()))
      failed("cannot resolve " + opts.host + ": no answer within connect_timeout_s " +
             std::to_string(opts.connect_timeout_s) + " s");
    return;
  }
  if (r->addresses.empty()) {
    failed("cannot resolve " + opts.host + ": " + r->error);
    return;
  }
  connect_to(r->addresses);
}

void MqttClient::Impl::connect_to(const std::vector<std::string>& addresses) {
  // Consecutive failures walk through the addresses of a name with several.
  const std::string& found =
      addresses[static_cast<std::size_t>(conn.attempts_in_outage() - 1) % addresses.size()];
  // Plain TCP connects to the address found, so the library looks nothing up. TLS needs the
  // name itself (libmosquitto checks the certificate against it and sends it as SNI), and the
  // library then resolves it again on this thread, right after the resolver answered: that
  // call is bounded by connect_timeout_s for the watchdog (Progress).
  const bool by_name = opts.tls.enabled && !host_is_numeric;
  address = by_name ? opts.host : found;  // by name: the library picks the address
  errno = 0;
  if (by_name)
    progress.enter_bounded_call(Clock::now(), std::chrono::seconds(opts.connect_timeout_s));
  // Non-blocking: the TCP connect goes on in the loop (the CONNECT properties were stored by
  // setup_handle()).
  const int rc =
      mosquitto_connect_bind_async(m, address.c_str(), opts.port, opts.keepalive_s, nullptr);
  const int err = errno;
  if (by_name) progress.leave_bounded_call(Clock::now());
  if (rc != MOSQ_ERR_SUCCESS) {
    failed(describe(rc, err));
    return;
  }
  conn.resolved(Clock::now());
}

void MqttClient::Impl::loop_once() {
  // Connected with batched reads: the socket wakes the loop only for kLowWaterBytes (or its
  // end), the loop wakes at least every read_interval_ms, and each iteration reads all that
  // came in since. A publish still wakes the loop at once (own_loop(): the client's eventfd;
  // over TLS: libmosquitto's socket pair).
  const bool is_connected = conn.phase() == Phase::kConnected;
  const bool batched = opts.read_interval_ms > 0 && is_connected;
  if (!is_connected) {
    connected_fd = -1;  // every connection's socket is new, even if its number is not
  } else if (const int fd = mosquitto_socket(m); fd != connected_fd) {
    connected_fd = fd;
    // With a log callback libmosquitto formats a line into a fresh buffer for every packet
    // (a debug line, dropped by on_log() unless traced). Connected over plain TCP the
    // library has nothing else to say: failures come back as return codes. Over TLS its
    // lines carry OpenSSL's reasons, so they stay on. Back on at the next attempt.
    if (!opts.tls.enabled && !logger->should_log(spdlog::level::trace)) set_library_log(false);
    if (batched && !detail::set_receive_low_water(fd, kLowWaterBytes))
      logger->debug("MQTT {}: SO_RCVLOWAT refused; reading each packet as it arrives", where());
  }
  errno = 0;
  const int timeout_ms = batched ? std::min(opts.loop_timeout_ms, opts.read_interval_ms) : opts.loop_timeout_ms;
  int rc = MOSQ_ERR_SUCCESS;
  if (batched && own_loop_used()) {
    rc = own_loop(timeout_ms);
  } else {
    rc = mosquitto_loop(m, timeout_ms, 1);
    if (rc == MOSQ_ERR_SUCCESS && batched) rc = read_waiting();
  }
  const int err = errno;
  const int refused = refused_reason.load();
  if (refused >= 0) {
    failed("the broker refused the connection: " + std::string(mosquitto_reason_string(refused)) +
           " (reason " + std::to_string(refused) + ")");
  } else if (rc != MOSQ_ERR_SUCCESS) {
    // A DISCONNECT from the broker (reason >= 0x80: session taken over, not authorized...)
    // says more than the socket error that follows it.
    const int reason = disconnect_reason.load();
    failed(reason >= 0x80 ? "the broker closed the connection: " +
                                std::string(mosquitto_reason_string(reason)) + " (reason " +
                                std::to_string(reason) + ")"
                          : describe(rc, err));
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
    failed("the broker closed the connection: " + std::string(mosquitto_reason_string(reason)) +
           " (reason " + std::to_string(reason) + ")");
  }
}

// mosquitto_loop_read() reads one packet per call when nothing of QoS > 0 is queued: call it
// while the socket has unread bytes. A packet that has only partly arrived is taken in as far
// as it came (the library keeps it), which empties the socket and ends the loop.
int MqttClient::Impl::read_waiting() {
  for (int packets = 0; packets < kMaxPacketsPerRead; ++packets) {
    const int fd = mosquitto_socket(m);
    if (fd < 0 || detail::unread_bytes(fd) == 0) return MOSQ_ERR_SUCCESS;
    const int rc = mosquitto_loop_read(m, 1);
    if (rc != MOSQ_ERR_SUCCESS) return rc;
  }
  return MOSQ_ERR_SUCCESS;
}

// Connected over plain TCP with batched reads, the loop is this, through libmosquitto's
// external-loop calls (mosquitto_socket, _want_write, _loop_read, _loop_write, _loop_misc).
// mosquitto_loop() also polls the library's socket pair, which gets a byte for every packet
// queued and gives back one byte per call: after a batch of n QoS 1 messages (n PUBACKs
// queued on this thread) it went round n more times, three system calls each, for nothing.
// Here the PUBACKs are written once the batch is read, and publish() wakes the poll through
// wake_fd. Nobody reads the library's socket pair meanwhile: once full (278 one-byte writes
// on Linux) its writes fail, which the library ignores, and mosquitto_loop() takes the bytes
// back, one per call, at the next attempt or stop(). (Over TLS the library's loop stays: its
// handshake state is not in the API.)
int MqttClient::Impl::own_loop(int timeout_ms) {
  const int fd = mosquitto_socket(m);
  if (fd < 0) return MOSQ_ERR_NO_CONN;
  const detail::SocketWait w = detail::wait_socket(fd, mosquitto_want_write(m), wake_fd, timeout_ms);
  if (w.failed) return MOSQ_ERR_ERRNO;
  if (w.woken) wake_fd.drain();
  // Readable with nothing to read is the stream's end or an error: the library reads it.
  int rc = w.readable && detail::unread_bytes(fd) == 0 ? mosquitto_loop_read(m, 1) : read_waiting();
  if (rc != MOSQ_ERR_SUCCESS || mosquitto_socket(m) < 0) return rc;
  if (mosquitto_want_write(m)) {
    rc = mosquitto_loop_write(m, 1);
    if (rc != MOSQ_ERR_SUCCESS || mosquitto_socket(m) < 0) return rc;
  }
  return mosquitto_loop_misc(m);
}

std::string MqttClient::Impl::where() const {
  return address.empty() || address == opts.host ? endpoint : endpoint + " (" + address + ")";
}

void MqttClient::Impl::failed(const std::string& why) {
  const auto now = Clock::now();
  const detail::Connection::Failure f = conn.fail(now);
  connected = false;
  last_failure = why;
  publish_state();
  if (f.was_connected) {
    counters.disconnects++;
    conn.outage_reported(now);
    rate_limited.log(*logger, spdlog::level::warn, "lost: " + why,
                     fmt::format("MQTT {}: connection lost: {}; reconnecting in {:.1f} s",
                                 where(), why, f.delay_s));
    if (handlers.on_disconnected) handlers.on_disconnected(disconnect_reason.load());
    return;
  }
  counters.connect_failures++;
  // The first failure of an outage, and any new reason, at once; the same reason again only
  // in the outage line (report_outage), at most every outage_log_interval_s.
  const std::string text =
      fmt::format("MQTT {}: cannot connect: {}; retrying in {:.1f} s (backing off; a summary every {} s while it lasts)",
                  where(), why, f.delay_s, opts.outage_log_interval_s);
  if (f.first_of_outage || why != logged_failure) {
    logger->warn("{}", text);
    logged_failure = why;
    conn.outage_reported(now);
  } else {
    logger->debug("{}", text);
  }
}

void MqttClient::Impl::report_outage(Clock::time_point now) {
  const double next_s = std::max(0.0, seconds(conn.next_attempt() - now));
  logger->warn("MQTT {}: not connected for {:.0f} s, {} attempts; last error: {}; next attempt "
               "in {:.1f} s",
               where(), seconds(now - conn.outage_since()), conn.attempts_in_outage(),
               last_failure, next_s);
}

void MqttClient::Impl::publish_state() {
  attempts_in_outage = conn.attempts_in_outage();
  next_attempt = conn.phase() == Phase::kIdle ? conn.next_attempt().time_since_epoch().count()
                                              : kNoAttempt;
}

// On the network thread, after the loop: the "offline" status, then a clean DISCONNECT.
void MqttClient::Impl::shutdown(Phase phase) {
  if (phase == Phase::kConnected && connected.load()) {
    // The answers awaited here are single small packets: back to a wakeup for each.
    if (opts.read_interval_ms > 0 && connected_fd >= 0 && connected_fd == mosquitto_socket(m))
      detail::set_receive_low_water(connected_fd, 1);
    connected_fd = -1;
    if (will) {
      offline_done = offline_acked = false;
      const int rc = mosquitto_publish_v5(m, &offline_mid, will->topic.c_str(),
                                          static_cast<int>(will->payload.size()),
                                          will->payload.data(), will->qos,
                                          will->retain, nullptr);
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
      const int reason = will && !offline_acked ? MQTT_RC_DISCONNECT_WITH_WILL_MSG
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
