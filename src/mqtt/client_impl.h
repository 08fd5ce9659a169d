// MqttClient's state, shared by the files of the adapter (internal to catenary_mqtt):
// handle_setup.cc (the libmosquitto handle), network_thread.cc (the loop and its reconnects),
// callbacks.cc (what libmosquitto calls), client.cc (the public methods).
#pragma once

#include <mosquitto.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "catenary/mqtt/client.h"
#include "connection.h"
#include "error_text.h"
#include "rate_limited_log.h"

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
  detail::Connection conn;
  bool connect_called = false;  // mosquitto_connect_bind_v5 has run once
  bool subscribed_once = false;
  std::set<int> internal_mids;  // status messages: not reported to on_delivered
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
  detail::RateLimitedLog rate_limited;
  std::mutex lib_error_mu;
  std::string last_lib_error;  // last MOSQ_LOG_ERR line, appended to failure messages

  // handle_setup.cc: the handle with every option, the callbacks registered.
  bool setup_handle(std::string* error);
  void register_callbacks();

  // network_thread.cc
  void run();
  bool begin_attempt(std::string* why);
  void failed(const std::string& why);
  void shutdown(Phase phase);

  // callbacks.cc: on the network thread, under the library's callback mutex.
  void on_connect(int rc, int flags);
  void on_disconnect(int rc);
  void on_publish(int mid, int reason);
  void on_message(const mosquitto_message& msg);
  void on_log(int level, const char* text);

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
  // The text of a failed library call, with the library's last error line.
  std::string describe(int rc, int err) {
    std::string text = detail::mosq_error_text(rc, err);
    const std::string lib = take_lib_error();
    if (!lib.empty()) text += " (" + lib + ")";
    return text;
  }
};

}  // namespace catenary::mqtt
