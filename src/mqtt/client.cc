#include "catenary/mqtt/client.h"

#include <fcntl.h>
#include <mosquitto.h>
#include <mqtt_protocol.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "library.h"

namespace catenary::mqtt {

namespace {

using Clock = std::chrono::steady_clock;

// A repeated identical warning is logged at most once per this interval (the repeats go to
// debug), so a broker that is down for a day does not fill the journal.
constexpr auto kRepeatLogInterval = std::chrono::seconds(30);
// How long stop() waits for the DISCONNECT to be written.
constexpr auto kDisconnectFlush = std::chrono::milliseconds(500);

std::string errno_text(int err) { return err ? std::strerror(err) : "unknown system error"; }

std::string mosq_error_text(int rc, int err) {
  if (rc == MOSQ_ERR_ERRNO) return errno_text(err);
  if (rc == MOSQ_ERR_KEEPALIVE) return "no answer from the broker within the keepalive";
  std::string text = mosquitto_strerror(rc);
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

// Why the socket of a pending attempt is dead, or empty while it lives. libmosquitto 2.0.11
// does not notice a refused connect while its TLS handshake is pending (SSL_connect keeps
// reporting SSL_ERROR_SYSCALL, taken as "try again"): without this the attempt would sit
// until connect_timeout_s.
std::string dead_socket_reason(int fd) {
  if (fd < 0) return {};
  int err = 0;
  socklen_t len = sizeof err;
  if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err != 0) return errno_text(err);
  tcp_info info{};
  len = sizeof info;
  if (getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &len) == 0 && info.tcpi_state == TCP_CLOSE)
    return "connection refused or reset";
  return {};
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

bool readable(const std::string& file) {
  std::ifstream in(file);
  return static_cast<bool>(in);
}

// Logs the first occurrence of a key at the given level, repeats within kRepeatLogInterval
// at debug, and the next one after the interval with the number of repeats.
class RateLimitedLog {
 public:
  void log(spdlog::logger& logger, spdlog::level::level_enum level, const std::string& key,
           const std::string& text) {
    int repeats = 0;
    {
      std::lock_guard lock(mu_);
      const auto now = Clock::now();
      if (entries_.size() > 256) entries_.clear();
      auto [it, fresh] = entries_.try_emplace(key, Entry{now, 0});
      if (!fresh) {
        if (now - it->second.last < kRepeatLogInterval) {
          ++it->second.suppressed;
          level = spdlog::level::debug;
        } else {
          repeats = it->second.suppressed;
          it->second = Entry{now, 0};
        }
      }
    }
    if (repeats > 0)
      logger.log(level, "{} ({} similar messages in the last {} s)", text, repeats,
                 std::chrono::duration_cast<std::chrono::seconds>(kRepeatLogInterval).count());
    else
      logger.log(level, "{}", text);
  }
  // Forgets every key starting with `prefix`: the next occurrence is logged at once.
  void forget_prefix(const std::string& prefix) {
    std::lock_guard lock(mu_);
    for (auto it = entries_.lower_bound(prefix);
         it != entries_.end() && it->first.compare(0, prefix.size(), prefix) == 0;)
      it = entries_.erase(it);
  }

 private:
  struct Entry {
    Clock::time_point last;
    int suppressed;
  };
  std::mutex mu_;
  std::map<std::string, Entry> entries_;
};

void check_topic_filter(const std::string& name, const std::string& filter,
                        std::vector<std::string>& problems) {
  if (filter.empty()) {
    problems.push_back(name + ": must not be empty");
  } else if (mosquitto_sub_topic_check2(filter.c_str(), filter.size()) != MOSQ_ERR_SUCCESS) {
    problems.push_back(name + ": \"" + filter +
                       "\" is not a valid topic filter (+ and # must fill a whole level, # "
                       "only last)");
  }
}

}  // namespace

bool Options::validate(std::string* error) const {
  std::vector<std::string> p;
  auto range = [&](const char* name, long long v, long long lo, long long hi) {
    if (v < lo || v > hi)
      p.push_back(std::string(name) + ": must be in " + std::to_string(lo) + ".." +
                  std::to_string(hi) + ", found " + std::to_string(v));
  };
  if (host.empty()) p.push_back("host: must not be empty");
  range("port", port, 1, 65535);
  if (client_id.empty())
    p.push_back("client_id: must not be empty (a fixed id keeps the session across reconnects)");
  else if (client_id.size() > 65535 ||
           mosquitto_validate_utf8(client_id.c_str(), static_cast<int>(client_id.size())) !=
               MOSQ_ERR_SUCCESS)
    p.push_back("client_id: must be valid UTF-8 of at most 65535 bytes");
  range("keepalive_s", keepalive_s, 5, 65535);
  range("connect_timeout_s", connect_timeout_s, 1, 3600);
  if (!password.empty() && username.empty())
    p.push_back("password: is set but username is empty");
  if (tls.enabled) {
    if (tls.ca_file.empty() && tls.ca_dir.empty())
      p.push_back("tls.ca_file: one of tls.ca_file and tls.ca_dir is required");
    if (!tls.ca_file.empty() && !readable(tls.ca_file))
      p.push_back("tls.ca_file: cannot read " + tls.ca_file);
    if (tls.cert_file.empty() != tls.key_file.empty())
      p.push_back(std::string(tls.cert_file.empty() ? "tls.cert_file" : "tls.key_file") +
                  ": tls.cert_file and tls.key_file go together");
    if (!tls.cert_file.empty() && !readable(tls.cert_file))
      p.push_back("tls.cert_file: cannot read " + tls.cert_file);
    if (!tls.key_file.empty() && !readable(tls.key_file))
      p.push_back("tls.key_file: cannot read " + tls.key_file);
  } else if (!tls.ca_file.empty() || !tls.ca_dir.empty() || !tls.cert_file.empty() ||
             tls.insecure_skip_verify) {
    p.push_back("tls.enabled: is false but other tls options are set");
  }
  if (will) {
    if (will->topic.empty())
      p.push_back("will.topic: must not be empty");
    else if (mosquitto_pub_topic_check2(will->topic.c_str(), will->topic.size()) !=
             MOSQ_ERR_SUCCESS)
      p.push_back("will.topic: \"" + will->topic + "\" is not a valid topic (no + or #)");
    range("will.qos", will->qos, 0, 2);
  } else if (!online_payload.empty()) {
    p.push_back("online_payload: needs a will (its topic is the status topic)");
  }
  if (!(backoff.min_s > 0) || backoff.min_s > 3600)
    p.push_back("backoff.min_s: must be in (0, 3600], found " + std::to_string(backoff.min_s));
  if (!(backoff.max_s >= backoff.min_s) || backoff.max_s > 86400)
    p.push_back("backoff.max_s: must be in [backoff.min_s, 86400], found " +
                std::to_string(backoff.max_s));
  if (!(backoff.jitter >= 0 && backoff.jitter < 1))
    p.push_back("backoff.jitter: must be in [0, 1), found " + std::to_string(backoff.jitter));
  range("max_inflight", max_inflight, 1, 65535);
  for (std::size_t i = 0; i < subscriptions.size(); ++i) {
    const std::string name = "subscriptions[" + std::to_string(i) + "]";
    check_topic_filter(name + ".filter", subscriptions[i].filter, p);
    range((name + ".qos").c_str(), subscriptions[i].qos, 0, 2);
  }
  if (max_payload_bytes == 0) p.push_back("max_payload_bytes: must be > 0");
  if (inbox_capacity == 0) p.push_back("inbox_capacity: must be > 0");
  range("loop_timeout_ms", loop_timeout_ms, 1, 10000);
  range("stop_timeout_ms", stop_timeout_ms, 0, 60000);
  if (p.empty()) return true;
  if (error) {
    error->clear();
    for (const auto& line : p) *error += line + "\n";
  }
  return false;
}

struct MqttClient::Impl {
  Impl(Options o, Handlers h, std::shared_ptr<spdlog::logger> l)
      : opts(std::move(o)),
        handlers(std::move(h)),
        logger(l ? std::move(l) : spdlog::default_logger()),
        backoff([&] {
          BackoffOptions b = opts.backoff;
          if (b.seed == 0) b.seed = fnv1a(opts.client_id);
          return b;
        }()) {}

  enum class Phase { kIdle, kConnecting, kConnected };

  // Configuration and collaborators.
  Options opts;
  Handlers handlers;
  std::shared_ptr<spdlog::logger> logger;
  std::string endpoint;  // "host:port" for messages

  // The library handle: created in start(), destroyed with the client.
  mosquitto* m = nullptr;

  // Lifecycle.
  std::mutex lifecycle_mu;
  bool started = false;
  bool stopped = false;
  std::atomic<bool> running{false};  // publish() accepted
  std::atomic<bool> stop_requested{false};
  std::mutex wake_mu;
  std::condition_variable wake_cv;
  std::thread thread;

  // State written on the network thread, read anywhere.
  std::atomic<bool> connected{false};
  std::atomic<int> refused_reason{-1};  // CONNACK reason code of a refused connect
  std::atomic<int> disconnect_reason{0};
  std::atomic<std::uint64_t> progress{0};
  std::atomic<Clock::rep> last_progress{Clock::now().time_since_epoch().count()};

  // Network thread only.
  Backoff backoff;
  bool connect_called = false;  // mosquitto_connect_bind_v5 has run once
  bool subscribed_once = false;
  std::set<int> internal_mids;  // status messages: not reported to on_delivered
  bool attempt_connected = false;  // CONNACK seen during the current attempt
  int offline_mid = -1;
  bool offline_done = false;   // the broker answered the offline status
  bool offline_acked = false;  // ... with success

  // Statistics.
  struct Counters {
    std::atomic<std::uint64_t> connect_attempts{0}, connects{0}, connect_failures{0},
        disconnects{0}, messages_in{0}, messages_out{0}, delivered{0}, publish_failures{0},
        dropped_oversize{0}, dropped_inbox_full{0};
  } counters;

  // Inbox.
  std::mutex inbox_mu;
  std::condition_variable inbox_cv;
  std::deque<Message> inbox;

  // Logging.
  RateLimitedLog rate_limited;
  std::mutex lib_error_mu;
  std::string last_lib_error;  // last MOSQ_LOG_ERR line, appended to failure messages

  bool start(std::string* error);
  void run();
  bool begin_attempt(std::string* why);
  bool probe(std::string* why);
  void failed(Phase& phase, Clock::time_point& next_attempt, const std::string& why);
  void shutdown(Phase phase);
  void bump_progress() {
    progress.fetch_add(1, std::memory_order_relaxed);
    last_progress.store(Clock::now().time_since_epoch().count(), std::memory_order_relaxed);
  }
  std::string take_lib_error() {
    std::lock_guard lock(lib_error_mu);
    std::string e;
    e.swap(last_lib_error);
    return e;
  }
  std::string describe(int rc, int err) {
    std::string text = mosq_error_text(rc, err);
    const std::string lib = take_lib_error();
    if (!lib.empty()) text += " (" + lib + ")";
    return text;
  }

  // libmosquitto callbacks: on the network thread, under the library's callback mutex.
  void on_connect(int rc, int flags);
  void on_disconnect(int rc);
  void on_publish(int mid, int reason);
  void on_message(const mosquitto_message& msg);
  void on_log(int level, const char* text);
};

namespace {
MqttClient::Impl* impl_of(void* obj) { return static_cast<MqttClient::Impl*>(obj); }
}  // namespace

bool MqttClient::Impl::start(std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!opts.validate(error)) return false;
  detail::ensure_library();
  endpoint = opts.host + ":" + std::to_string(opts.port);

  // clean_session=false is clean_start=false under MQTT 5: resume the session if any.
  m = mosquitto_new(opts.client_id.c_str(), false, this);
  if (m == nullptr) return fail("mosquitto_new failed: " + errno_text(errno));
  mosquitto_int_option(m, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  // Other threads publish while the network thread runs the loop.
  mosquitto_threaded_set(m, true);
  int rc = mosquitto_int_option(m, MOSQ_OPT_SEND_MAXIMUM, opts.max_inflight);
  if (rc != MOSQ_ERR_SUCCESS) return fail("max_inflight: " + mosq_error_text(rc, errno));
  if (!opts.username.empty()) {
    rc = mosquitto_username_pw_set(m, opts.username.c_str(),
                                   opts.password.empty() ? nullptr : opts.password.c_str());
    if (rc != MOSQ_ERR_SUCCESS) return fail("username: " + mosq_error_text(rc, errno));
  }
  if (opts.tls.enabled) {
    auto opt = [](const std::string& s) { return s.empty() ? nullptr : s.c_str(); };
    rc = mosquitto_tls_set(m, opt(opts.tls.ca_file), opt(opts.tls.ca_dir), opt(opts.tls.cert_file),
                           opt(opts.tls.key_file), nullptr);
    if (rc != MOSQ_ERR_SUCCESS)
      return fail("tls: the library refused the CA/certificate/key files: " +
                  mosq_error_text(rc, errno));
    if (opts.tls.insecure_skip_verify) {
      // SSL_VERIFY_NONE (0) and no host name check: the only way verification goes off.
      mosquitto_tls_opts_set(m, 0, nullptr, nullptr);
      mosquitto_tls_insecure_set(m, true);
      logger->warn("MQTT {}: TLS certificate verification is DISABLED "
                   "(tls.insecure_skip_verify); the connection can be intercepted",
                   endpoint);
    }
  }
  if (opts.will) {
    mosquitto_property* will_props = nullptr;
    if (opts.will->delay_s > 0)
      mosquitto_property_add_int32(&will_props, MQTT_PROP_WILL_DELAY_INTERVAL,
                                   opts.will->delay_s);
    rc = mosquitto_will_set_v5(m, opts.will->topic.c_str(),
                               static_cast<int>(opts.will->payload.size()),
                               opts.will->payload.data(), opts.will->qos, opts.will->retain,
                               will_props);
    if (rc != MOSQ_ERR_SUCCESS) {
      mosquitto_property_free_all(&will_props);
      return fail("will: " + mosq_error_text(rc, errno));
    }
  }

  mosquitto_connect_v5_callback_set(
      m, [](mosquitto*, void* obj, int rc2, int flags, const mosquitto_property*) {
        impl_of(obj)->on_connect(rc2, flags);
      });
  mosquitto_disconnect_v5_callback_set(m, [](mosquitto*, void* obj, int rc2,
                                             const mosquitto_property*) {
    impl_of(obj)->on_disconnect(rc2);
  });
  mosquitto_publish_v5_callback_set(
      m, [](mosquitto*, void* obj, int mid, int reason, const mosquitto_property*) {
        impl_of(obj)->on_publish(mid, reason);
      });
  mosquitto_message_v5_callback_set(m, [](mosquitto*, void* obj, const mosquitto_message* msg,
                                          const mosquitto_property*) {
    impl_of(obj)->on_message(*msg);
  });
  mosquitto_log_callback_set(m, [](mosquitto*, void* obj, int level, const char* text) {
    impl_of(obj)->on_log(level, text);
  });

  running = true;
  thread = std::thread([this] { run(); });
  return true;
}

// The network thread. Phases: kIdle (backing off, no socket), kConnecting (an attempt is
// under way: TCP/TLS/CONNECT sent, no CONNACK yet), kConnected. Every library error, of any
// kind (TLS, EPROTO, DNS, keepalive, refused), takes the same path: back to kIdle with a
// capped backoff, then mosquitto_reconnect_async(). This is what loop_forever() does not do.
void MqttClient::Impl::run() {
  Phase phase = Phase::kIdle;
  Clock::time_point next_attempt = Clock::now();
  Clock::time_point attempt_started{};
  const auto loop_timeout = std::chrono::milliseconds(opts.loop_timeout_ms);
  const auto connect_timeout = std::chrono::seconds(opts.connect_timeout_s);

  while (!stop_requested.load()) {
    const auto now = Clock::now();
    if (phase == Phase::kIdle) {
      if (now >= next_attempt) {
        std::string why;
        refused_reason = -1;
        take_lib_error();
        if (begin_attempt(&why)) {
          phase = Phase::kConnecting;
          attempt_started = Clock::now();
        } else if (!stop_requested.load()) {
          failed(phase, next_attempt, why);
        }
      } else {
        std::unique_lock lock(wake_mu);
        wake_cv.wait_until(lock, std::min(next_attempt, now + loop_timeout),
                           [this] { return stop_requested.load(); });
      }
    } else {
      errno = 0;
      const int rc = mosquitto_loop(m, opts.loop_timeout_ms, 1);
      const int err = errno;
      const int refused = refused_reason.load();
      if (refused >= 0) {
        failed(phase, next_attempt,
               "the broker refused the connection: " + std::string(mosquitto_reason_string(refused)) +
                   " (reason " + std::to_string(refused) + ")");
      } else if (rc != MOSQ_ERR_SUCCESS) {
        failed(phase, next_attempt, describe(rc, err));
      } else if (phase == Phase::kConnecting) {
        std::string dead;
        if (connected.load()) {
          phase = Phase::kConnected;
          backoff.reset();
        } else if (!(dead = dead_socket_reason(mosquitto_socket(m))).empty()) {
          failed(phase, next_attempt, dead);
        } else if (Clock::now() - attempt_started > connect_timeout) {
          failed(phase, next_attempt,
                 "no CONNACK within connect_timeout_s " + std::to_string(opts.connect_timeout_s) +
                     " s" + [&] {
                       const std::string lib = take_lib_error();
                       return lib.empty() ? std::string() : " (" + lib + ")";
                     }());
        }
      } else if (!connected.load()) {
        const int reason = disconnect_reason.load();
        failed(phase, next_attempt,
               "the broker closed the connection: " + std::string(mosquitto_reason_string(reason)) +
                   " (reason " + std::to_string(reason) + ")");
      }
    }
    bump_progress();
  }
  shutdown(phase);
  bump_progress();
}

bool MqttClient::Impl::begin_attempt(std::string* why) {
  counters.connect_attempts++;
  attempt_connected = false;
  int rc;
  errno = 0;
  if (!connect_called) {
    // mosquitto_connect_bind_v5 is the only call that takes CONNECT properties (the session
    // expiry); the library keeps them for every later reconnect (checked on 2.0.11 by the
    // persistent-session test). It blocks in the TCP connect, which to a silent host lasts
    // minutes: a bounded, stop-aware probe first makes sure the host answers.
    if (!probe(why)) return false;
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

// A non-blocking TCP connect to the broker, bounded by connect_timeout_s and by stop().
bool MqttClient::Impl::probe(std::string* why) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string port = std::to_string(opts.port);
  const int gai = getaddrinfo(opts.host.c_str(), port.c_str(), &hints, &res);
  if (gai != 0) {
    *why = "cannot resolve " + opts.host + ": " + gai_strerror(gai);
    return false;
  }
  const auto deadline = Clock::now() + std::chrono::seconds(opts.connect_timeout_s);
  std::string last = "no address";
  bool ok = false;
  for (addrinfo* ai = res; ai != nullptr && !ok && !stop_requested.load(); ai = ai->ai_next) {
    const int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                          ai->ai_protocol);
    if (fd < 0) {
      last = errno_text(errno);
      continue;
    }
    int err = connect(fd, ai->ai_addr, ai->ai_addrlen) == 0 ? 0 : errno;
    if (err == EINPROGRESS) {
      err = ETIMEDOUT;
      while (!stop_requested.load() && Clock::now() < deadline) {
        pollfd pfd{fd, POLLOUT, 0};
        if (poll(&pfd, 1, opts.loop_timeout_ms) > 0) {
          socklen_t len = sizeof err;
          if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) err = errno;
          break;
        }
        bump_progress();
      }
    }
    close(fd);
    if (err == 0)
      ok = true;
    else
      last = errno_text(err);
  }
  freeaddrinfo(res);
  if (!ok) *why = last;
  return ok;
}

void MqttClient::Impl::failed(Phase& phase, Clock::time_point& next_attempt,
                              const std::string& why) {
  const bool was_connected = phase == Phase::kConnected || attempt_connected;
  attempt_connected = false;
  connected = false;
  phase = Phase::kIdle;
  const double delay_s = backoff.next_s();
  next_attempt = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(delay_s));
  if (was_connected) {
    counters.disconnects++;
    rate_limited.log(*logger, spdlog::level::warn, "lost: " + why,
                     fmt::format("MQTT {}: connection lost: {}; reconnecting in {:.1f} s",
                                 endpoint, why, delay_s));
    if (handlers.on_disconnected) handlers.on_disconnected(disconnect_reason.load());
  } else {
    counters.connect_failures++;
    rate_limited.log(*logger, spdlog::level::warn, "connect: " + why,
                     fmt::format("MQTT {}: cannot connect: {}; retrying in {:.1f} s", endpoint,
                                 why, delay_s));
  }
}

void MqttClient::Impl::on_connect(int rc, int flags) {
  if (rc != 0) {
    refused_reason = rc;
    return;
  }
  const bool session_present = (flags & 1) != 0;
  connected = true;
  attempt_connected = true;
  counters.connects++;
  disconnect_reason = 0;
  logger->info("MQTT {}: connected as {} (session {})", endpoint, opts.client_id,
               session_present ? "resumed" : "new");
  if (opts.tls.insecure_skip_verify)
    logger->warn("MQTT {}: connected WITHOUT TLS certificate verification "
                 "(tls.insecure_skip_verify)",
                 endpoint);
  // No session at the broker (or our first connection: a resumed session from an earlier
  // run may hold other subscriptions than this configuration): subscribe to everything.
  if (!session_present || !subscribed_once) {
    for (const Subscription& s : opts.subscriptions) {
      const int src = mosquitto_subscribe_v5(m, nullptr, s.filter.c_str(), s.qos, 0, nullptr);
      if (src != MOSQ_ERR_SUCCESS)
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
  // A new outage after this connection is reported at once, not as a repeat.
  rate_limited.forget_prefix("connect: ");
  rate_limited.forget_prefix("lost: ");
  if (handlers.on_connected) handlers.on_connected(session_present);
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
  if (handlers.on_message) {
    counters.messages_in++;
    handlers.on_message(std::move(out));
    return;
  }
  {
    std::lock_guard lock(inbox_mu);
    if (inbox.size() < opts.inbox_capacity) {
      inbox.push_back(std::move(out));
      counters.messages_in++;
      inbox_cv.notify_one();
      return;
    }
  }
  counters.dropped_inbox_full++;
  drop("inbox", "inbox full (inbox_capacity " + std::to_string(opts.inbox_capacity) + ")");
}

void MqttClient::Impl::on_log(int level, const char* text) {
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
      const int reason =
          opts.will && !offline_acked ? MQTT_RC_DISCONNECT_WITH_WILL_MSG : MQTT_RC_NORMAL_DISCONNECTION;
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
  return impl_->start(error);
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
  return reject(mosq_error_text(rc, err));
}

std::optional<Message> MqttClient::pop_message(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->inbox_mu);
  if (!impl_->inbox_cv.wait_for(lock, timeout, [&] { return !impl_->inbox.empty(); }))
    return std::nullopt;
  Message m = std::move(impl_->inbox.front());
  impl_->inbox.pop_front();
  return m;
}

bool MqttClient::connected() const { return impl_->connected.load(); }

std::uint64_t MqttClient::progress() const { return impl_->progress.load(); }

std::chrono::steady_clock::time_point MqttClient::last_progress() const {
  return Clock::time_point(Clock::duration(impl_->last_progress.load()));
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
  return s;
}

const Options& MqttClient::options() const { return impl_->opts; }

}  // namespace catenary::mqtt
