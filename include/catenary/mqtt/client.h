// The MQTT adapter: libmosquitto (MQTT 5) behind one class with its own network thread
// that reconnects forever with a capped backoff. Design and delivery guarantees: docs/mqtt.md.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/mqtt/backoff.h"

namespace spdlog {
class logger;
}

namespace catenary::mqtt {

struct TlsOptions {
  bool enabled = false;
  std::string ca_file;   // PEM CA bundle the broker's certificate must chain to, or
  std::string ca_dir;    // a c_rehash'ed directory of CA certificates (one of the two)
  std::string cert_file; // client certificate (PEM), with key_file, or neither
  std::string key_file;
  // Turns certificate and host name verification off. Only for a lab; honoured only when
  // set explicitly and logged as a warning on every connection. Nothing else disables it.
  bool insecure_skip_verify = false;
};

// The last will, set before every connect: the broker publishes it when the connection is
// lost without a DISCONNECT (crash, kill, network loss, keepalive timeout).
struct Will {
  std::string topic;    // e.g. "catenary/yaoqiao/main/status"
  std::string payload;  // e.g. {"state":"offline"}
  int qos = 1;
  bool retain = true;
  std::uint32_t delay_s = 0;  // MQTT 5 will delay: a reconnect within it cancels the will
};

// Which retained messages the broker sends when a subscription is made (MQTT 5 "Retain
// Handling", bits 4-5 of the subscription options).
enum class RetainHandling {
  kSendOnSubscribe = 0,  // those matching the filter, at every SUBSCRIBE (MQTT's default)
  kSendIfNew = 1,        // only when the subscription did not exist yet at the broker
  // Never: for command filters, where a retained command must not be carried out again on
  // every connection.
  kDoNotSend = 2,
};

struct Subscription {
  std::string filter;  // topic filter, wildcards allowed
  int qos = 1;
  RetainHandling retain_handling = RetainHandling::kSendOnSubscribe;
};

struct Options {
  std::string host;            // broker host name or address
  int port = 1883;             // 1..65535 (8883 is the usual TLS port)
  std::string client_id;       // fixed and unique: the broker keys the session on it
  int keepalive_s = 30;        // 5..65535; a silent broker is noticed after about 1-2x this
  int connect_timeout_s = 10;  // no CONNACK this long after an attempt started: retry
  std::string username;        // empty: anonymous
  std::string password;        // see read_password_file(); needs a username
  TlsOptions tls;
  std::uint32_t session_expiry_s = 3600;  // MQTT 5 session expiry sent on every CONNECT
  // MQTT 5 Clean Start on every CONNECT: the broker discards any session of this client id
  // (Sparkplug's edge node connects so, with session_expiry_s 0). False: resume it.
  bool clean_start = false;
  std::optional<Will> will;
  // When set (and will is set): published retained to will->topic, with will->qos, on
  // every connection; stop() publishes will->payload there before a clean disconnect.
  std::string online_payload;
  BackoffOptions backoff;
  int max_inflight = 20;                  // outgoing QoS>0 messages in flight, 1..65535
  std::vector<Subscription> subscriptions;
  std::size_t max_payload_bytes = 1 << 20;  // larger incoming payloads are dropped, counted
  // Sent as the MQTT 5 Maximum Packet Size on CONNECT: max_packet_bytes() =
  // max_payload_bytes + packet_overhead_bytes (fixed header, topic, properties). The broker
  // does not send a larger PUBLISH at all (it drops it and logs it), so the client never reads
  // a packet into memory only to drop it; payloads just over max_payload_bytes still come and
  // are dropped and counted here.
  std::size_t packet_overhead_bytes = 4096;
  std::size_t inbox_capacity = 10000;       // messages waiting for pop_message()
  std::size_t inbox_max_bytes = 64u << 20;  // ... and their topic and payload bytes
  // The backoff starts again from backoff.min_s only after a connection has stayed up this
  // long, not at its CONNACK: a connection the broker drops at once (two clients with this
  // client id taking the session from each other, an ACL or quota that disconnects) is backed
  // off like a failed attempt. 0: at the CONNACK.
  double stable_connection_s = 10;
  // While it cannot connect: a line with the attempts, the last error and the next attempt,
  // at most this often (the first failure and each new reason are logged at once).
  int outage_log_interval_s = 30;
  int loop_timeout_ms = 100;                // one network-loop iteration waits at most this
  // While connected, incoming data is read at most this long after it arrived, all of it at
  // once: one wakeup of the network thread per interval instead of one per message (at
  // 110 messages/s, most of its CPU). Outgoing packets are still written at once, but their
  // PUBACKs are read with the rest: at most max_inflight QoS > 0 publishes per interval. For a
  // subscriber of fast streams (the daemon: 50); 0, the default: every packet as it arrives.
  int read_interval_ms = 0;
  // wait_batch(): messages on these filters end the wait at once (an operator's command);
  // others wait for the deadline, or until batch_wake_messages of them are in the inbox.
  std::vector<std::string> urgent_filters;
  std::size_t batch_wake_messages = 256;
  int stop_timeout_ms = 2000;               // stop() waits this long for "offline" acked

  // The Maximum Packet Size the client announces (see packet_overhead_bytes).
  std::size_t max_packet_bytes() const { return max_payload_bytes + packet_overhead_bytes; }

  // True when every option is usable; otherwise false and `error` lists one problem per
  // line, each naming the option ("port: must be in 1..65535, found 0").
  bool validate(std::string* error) const;
};

// One received message, copied out of the library's buffers.
struct Message {
  std::string topic;
  std::string payload;
  int qos = 0;
  // True for a retained message the broker sends because of a new subscription; false for
  // every message forwarded live, even one published with retain (MQTT 5, retain as
  // published off).
  bool retain = false;
  std::chrono::system_clock::time_point received;  // for recorded logs
  // The same instant on the monotonic clock: what the daemon schedules on (a step of the wall
  // clock between receipt and handling does not move it).
  std::chrono::steady_clock::time_point received_mono;
};

// A received message that was not handed on.
struct Dropped {
  std::string topic;
  std::size_t payload_bytes = 0;
  std::string reason;  // "payload of 2000 bytes exceeds max_payload_bytes 100", "inbox full"
};

// The broker's answer (SUBACK) to the subscription of one configured filter.
struct SubscribeResult {
  std::string filter;
  // MQTT 5 SUBACK reason code: 0, 1 or 2 the QoS granted; >= 0x80 refused: 0x87 not authorized
  // (the broker's ACL), 0x8F topic filter invalid, 0x97 quota exceeded, ...
  int reason_code = 0;
  bool granted() const { return reason_code < 0x80; }
};

// The outcome of publish(). A QoS>0 message that is accepted (kSent or kQueued) is kept by
// the library until the broker acknowledges it, across reconnects, in memory only; its fate
// is reported once through Handlers::on_delivered(mid, ...). Never publish it again.
struct PublishResult {
  enum class Status {
    kSent,      // handed to the connection
    kQueued,    // not connected now: queued, sent after the next connect (QoS>0 only)
    kRejected,  // not accepted (bad topic, too large, QoS 0 while offline, stopped)
  };
  Status status = Status::kRejected;
  int mid = 0;        // message id, valid unless kRejected
  std::string error;  // kRejected: why
  bool accepted() const { return status != Status::kRejected; }
};

struct Stats {
  std::uint64_t connect_attempts = 0;
  std::uint64_t connects = 0;        // CONNACK with success
  std::uint64_t connect_failures = 0;
  std::uint64_t disconnects = 0;     // losses of an established connection
  std::uint64_t messages_in = 0;     // handed on
  std::uint64_t messages_out = 0;    // publish() accepted
  std::uint64_t delivered = 0;       // acknowledged with success
  std::uint64_t publish_failures = 0;  // acknowledged with a reason code >= 0x80
  std::uint64_t dropped_oversize = 0;
  std::uint64_t dropped_inbox_full = 0;    // beyond inbox_capacity or inbox_max_bytes
  std::uint64_t subscriptions_refused = 0;  // SUBACK reason codes >= 0x80
  // While it is not connected (for systemd's STATUS=): the attempts since the connection was
  // last up for stable_connection_s (or since start), 0 once it is; and when the next attempt
  // starts, nullopt while one is under way or the connection is up.
  std::uint64_t attempts_in_outage = 0;
  std::optional<std::chrono::steady_clock::time_point> next_attempt;
};

// Called on the network thread. Each must return quickly; each may call publish(), none
// may call stop() or destroy the client.
struct Handlers {
  std::function<void(bool session_present)> on_connected;  // after resubscribing
  std::function<void(int reason_code)> on_disconnected;    // an established connection lost
  // The broker acknowledged (QoS>0) or the library wrote (QoS 0) message `mid`. ok is false
  // for MQTT 5 reason codes >= 0x80 (not authorized, packet too large, quota...); 16 (no
  // matching subscribers) is a success.
  std::function<void(int mid, bool ok, int reason_code)> on_delivered;
  // When set, receives every accepted message instead of the inbox (pop_message()).
  std::function<void(Message&&)> on_message;
  std::function<void(const Dropped&)> on_dropped;
  // The broker granted or refused a configured subscription (after each connection on which
  // the client subscribes, see on_connected). A refusal is also logged as an error and
  // counted (Stats::subscriptions_refused): nothing will arrive on that filter.
  std::function<void(const SubscribeResult&)> on_subscribed;
  // Before every connection attempt: the will of that connection, replacing Options::will
  // from then on (also for stop(), which publishes its payload before the clean disconnect).
  // For a will that changes per connection, as Sparkplug's NDEATH carrying the bdSeq of its
  // CONNECT. nullopt keeps the will as it is.
  std::function<std::optional<Will>()> before_connect;
};

class MqttClient {
 public:
  // `logger` null: spdlog's default logger.
  explicit MqttClient(Options options, Handlers handlers = {},
                      std::shared_ptr<spdlog::logger> logger = nullptr);
  ~MqttClient();  // stop()
  MqttClient(const MqttClient&) = delete;
  MqttClient& operator=(const MqttClient&) = delete;

  // Validates the options, sets up the library and starts the network thread, which
  // connects in the background (a broker that is down is not an error: it retries
  // forever). Never blocks on the network. False with `error` when the options are
  // invalid or the library refuses them; start() may be called once.
  bool start(std::string* error);

  // Publishes "offline" (Options::online_payload) and waits for its acknowledgement at most
  // stop_timeout_ms, disconnects cleanly and joins the network thread. Idempotent.
  void stop();

  // Thread-safe; never blocks on the network. See PublishResult.
  PublishResult publish(std::string_view topic, std::string_view payload, int qos, bool retain);

  // While one lives, publish() (from any thread) does not wake the network thread; the
  // last to end wakes it once, which then writes everything queued meanwhile: a burst of
  // messages costs one wakeup instead of one each. Meant to span a few publishes in a row,
  // never a wait.
  class WakeupBatch {
   public:
    explicit WakeupBatch(MqttClient& client);
    ~WakeupBatch();
    WakeupBatch(const WakeupBatch&) = delete;
    WakeupBatch& operator=(const WakeupBatch&) = delete;

   private:
    MqttClient& client_;
  };

  // The oldest message of the inbox, waiting up to `timeout`; nullopt when none came.
  std::optional<Message> pop_message(std::chrono::milliseconds timeout);
  // Waits until `deadline`, or until a message on one of Options::urgent_filters or
  // Options::batch_wake_messages messages are in the inbox, without waking for each message
  // (a consumer that handles the inbox on a period: one wakeup per period, not per message).
  // True when the inbox holds a message; pop_message(0) then takes them.
  bool wait_batch(std::chrono::steady_clock::time_point deadline);

  bool connected() const;
  // Bumped each time the network thread completes one iteration (a loop call, a slice of a
  // backoff wait or of a name lookup), and with the clock during a bounded library call (at
  // most connect_timeout_s): the daemon pings the systemd watchdog only while this moves.
  std::uint64_t progress() const;
  std::chrono::steady_clock::time_point last_progress() const;
  Stats stats() const;
  const Options& options() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace catenary::mqtt
