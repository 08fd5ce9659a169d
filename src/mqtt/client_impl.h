// MqttClient's state, shared by the files of the adapter (internal to catenary_mqtt):
// handle_setup.cc (the libmosquitto handle), network_thread.cc (the loop and its reconnects),
// callbacks.cc (what libmosquitto calls), client.cc (the public methods).
#pragma once

#include <mosquitto.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "catenary/mqtt/client.h"
#include "connection.h"
#include "error_text.h"
#include "progress.h"
#include "rate_limited_log.h"
#include "resolver.h"
#include "socket_state.h"

namespace catenary::mqtt {

struct MqttClient::Impl {
  using Clock = std::chrono::steady_clock;
  using Phase = detail::Connection::Phase;

  Impl(Options o, Handlers h, std::shared_ptr<spdlog::logger> l);

  // Configuration and collaborators.
  Options opts;
  Handlers handlers;
  std::shared_ptr<spdlog::logger> logger;
  std::string endpoint;  // "host:port" for messages
  bool host_is_numeric = false;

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
  detail::Progress progress{Clock::now()};
  // Copies of the Connection's state for stats().
  static constexpr Clock::rep kNoAttempt = std::numeric_limits<Clock::rep>::min();
  std::atomic<std::uint64_t> attempts_in_outage{0};
  std::atomic<Clock::rep> next_attempt{kNoAttempt};

  // Network thread only.
  // Batched reads (Options::read_interval_ms): the socket wakes the loop by itself once this
  // much is waiting, about 2 s of the paper's sensor streams, so a faster feed is not held
  // back by the interval; at most kMaxPacketsPerRead packets per iteration keep the loop's
  // progress and stop() seen.
  static constexpr int kLowWaterBytes = 64 * 1024;
  static constexpr int kMaxPacketsPerRead = 4096;
  int connected_fd = -1;  // the connected socket seen last (low-water mark and log set on it)
  // Batched over plain TCP the loop is the client's own (own_loop()): publish() from other
  // threads wakes its poll through this.
  detail::WakeFd wake_fd;
  std::atomic<int> wakeup_batches{0};      // MqttClient::WakeupBatch objects alive
  std::atomic<bool> wakeup_pending{false};  // a publish during one of them
  bool own_loop_used() const { return opts.read_interval_ms > 0 && !opts.tls.enabled; }
  detail::Connection conn;
  detail::Resolver resolver{detail::default_resolve_function()};
  std::string address;         // of the current or last attempt
  std::string last_failure;    // why the last attempt or connection failed
  std::string logged_failure;  // the last reason logged at warning level
  bool subscribed_once = false;
  std::map<int, Subscription> pending_subscriptions;  // SUBSCRIBE mid -> its subscription
  std::optional<Will> will;  // of the current or next connection (Options::will, before_connect)
  std::set<int> internal_mids;  // status messages: not reported to on_delivered
  int offline_mid = -1;
  bool offline_done = false;   // the broker answered the offline status
  bool offline_acked = false;  // ... with success

  // Statistics.
  struct Counters {
    std::atomic<std::uint64_t> connect_attempts{0}, connects{0}, connect_failures{0},
        disconnects{0}, messages_in{0}, messages_out{0}, delivered{0}, publish_failures{0},
        dropped_oversize{0}, dropped_inbox_full{0}, subscriptions_refused{0};
  } counters;

  // Inbox.
  std::mutex inbox_mu;
  std::condition_variable inbox_cv;
  std::deque<Message> inbox;
  std::size_t inbox_bytes = 0;  // topic and payload bytes of the messages in the inbox
  bool batch_waiting = false;   // the consumer is in wait_batch(): wake it only when due
  bool urgent_arrived = false;  // a message on Options::urgent_filters since wait_batch()

  // Logging.
  detail::RateLimitedLog rate_limited;
  std::mutex lib_error_mu;
  std::string last_lib_error;  // last MOSQ_LOG_ERR line, appended to failure messages

  // handle_setup.cc: the handle with every option, the callbacks registered.
  bool setup_handle(std::string* error);
  bool store_connect_properties(std::string* error);
  bool set_will(const Will& w, std::string* error);
  void register_callbacks();

  // network_thread.cc
  void run();
  void begin_attempt(Clock::time_point now);
  void continue_resolving();
  void connect_to(const std::vector<std::string>& addresses);
  void loop_once();
  int read_waiting();  // a mosquitto_loop_read() result
  int own_loop(int timeout_ms);  // one iteration, a mosquitto_loop() result
  void failed(const std::string& why);
  void report_outage(Clock::time_point now);
  void publish_state();
  void shutdown(Phase phase);
  std::string where() const;  // "host:port", with the address connected to when it differs

  // callbacks.cc: on the network thread, under the library's callback mutex.
  void on_connect(int rc, int flags);
  void on_disconnect(int rc);
  void on_publish(int mid, int reason);
  void on_subscribe(int mid, int count, const int* reasons);
  void on_message(const mosquitto_message& msg);
  void on_log(int level, const char* text);
  // The library's log lines on or off (on for every attempt, see loop_once()).
  void set_library_log(bool on);
  bool library_log_on = false;

  std::string take_lib_error() {
    std::lock_guard lock(lib_error_mu);
    std::string e;
    e.swap(last_lib_error);
    return e;
  }
  // The text of a failed library call, with the library's last error line.
  std::string describe(int rc, int err) {
    std::string text = detail::mosq_error_text(rc, err);
    const std::string lib = take_lib_error();
    if (!lib.empty()) text += " (" + lib + ")";
    return text;
  }
};

}  // namespace catenary::mqtt
