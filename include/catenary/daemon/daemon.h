// catenaryd, the live service: wires the configuration, the alarm state store and outbox, the
// background predictor, the monitoring pipeline (service::Monitor) and the MQTT client, and
// talks to systemd (READY, STATUS, WATCHDOG, STOPPING). Design: docs/daemon.md.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/alarm/outbox.h"
#include "catenary/alarm/state_store.h"
#include "catenary/config/daemon_config.h"
#include "catenary/daemon/sparkplug_output.h"
#include "catenary/daemon/service_clock.h"
#include "catenary/daemon/timer_set.h"
#include "catenary/daemon/watchdog.h"
#include "catenary/history/history_output.h"
#include "catenary/ingest/rejection.h"
#include "catenary/mqtt/client.h"
#include "catenary/service/monitor.h"
#include "catenary/service/output.h"
#include "catenary/service/predictor.h"
#include "catenary/sparkplug/gateway_input.h"
#include "catenary/wire/message.h"
#include "catenary/wire/origin.h"

namespace spdlog {
class logger;
}

namespace catenary::daemon {

// Exit codes of catenaryd.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      // runtime failure (state directory, credentials, ...)
inline constexpr int kExitUsage = 2;        // bad command line or configuration

struct Counters {
  std::uint64_t loop_iterations = 0;
  std::uint64_t published = 0;         // accepted by the client
  std::uint64_t publish_rejected = 0;
  std::uint64_t outbox_added = 0;
  std::uint64_t outbox_failures = 0;   // add() or mark_delivered() could not write
  std::uint64_t state_saves = 0;
  std::uint64_t state_save_failures = 0;
  std::uint64_t reconnect_republishes = 0;
  std::uint64_t reloads = 0;
  std::uint64_t reloads_refused = 0;
  std::uint64_t clock_steps = 0;       // wall-clock steps detected (and logged, once each)
};

// Where the daemon reads the time: the wall clock and a monotonic one together
// (read_system_clocks() in production; a test gives its own, service_clock.h).
using ClockSource = std::function<ClockReading()>;

// gateway_feed.cc: the gateway input of a configuration (null without channels read from
// Sparkplug gateways), and the filters the main connection subscribes to: the pipeline's
// inputs and commands, and the gateways' topics.
std::unique_ptr<sparkplug::GatewayInput> make_gateway_input(const config::DaemonConfig& config);
std::vector<std::string> input_subscriptions(const service::Monitor& monitor, const sparkplug::GatewayInput* gateway);

class Daemon {
 public:
  // Loads and validates the configuration, opens the state directory (created 0700 when
  // missing), the outbox and the saved alarm states (a bad state file is logged, kept aside
  // as alarms.json.bad, and the daemon starts with fresh states), and builds the pipeline.
  // nullptr with `error` and `exit_code` (kExitUsage: configuration; kExitFailure: state
  // directory, outbox, password) when it cannot run.
  // `clock`: where time is read (empty: read_system_clocks()).
  static std::unique_ptr<Daemon> create(const std::string& config_file, std::string* error,
                                        int* exit_code, ClockSource clock = {});
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Starts the MQTT client, sends READY=1 and runs the main loop on the calling thread until
  // a stop is requested (signal or request_stop()); then STOPPING=1, saves the alarm states
  // and stops the client ("offline"). Returns the exit code.
  int run();

  // Async-signal-safe and thread-safe: only set flags.
  void request_stop() { stop_requested_ = true; }
  void request_reload() { reload_requested_ = true; }

  const Counters& counters() const { return counters_; }  // main-loop thread only

 private:
  Daemon() = default;
  bool init(const std::string& config_file, std::string* error, int* exit_code);
  bool make_client(std::string* error);
  void republish_after_connect();
  void handle(std::vector<wire::OutMessage>& out, double now_s);
  void publish_natively(const std::vector<wire::OutMessage>& out);
  bool output_command(std::string_view topic, std::string_view payload, double now_s, std::vector<wire::OutMessage>& out);
  void take_output_commands(double now_s, std::vector<wire::OutMessage>& out);
  void publish_event(const std::string& topic, const std::string& payload, bool retain,
                     std::uint64_t event_id);
  void publish_plain(const wire::OutMessage& m);
  void on_delivered(int mid, bool ok, int reason);
  void save_state();
  std::size_t republish_pending();       // the outbox's pending events not in flight: how many
  // storage.cc: the saved states at start, the history (re)opened, daemon/storage.
  std::optional<alarm::EngineSnapshot> restore_states();  // the snapshot restored, if any
  void open_history(double now_s);
  std::vector<std::string> storage_problems() const;
  void check_storage(double now_s, std::vector<wire::OutMessage>& out);
  void reload();                         // reload.cc
  void periodic(double now_s);
  // Reads the clock source: service time now (service_clock.h). A wall-clock step is logged
  // once and the monitor's shown times follow the wall clock from then on.
  double service_now_s();
  double wall_of(double service_s) const { return clock_->to_wall_s(service_s); }
  std::string status_line() const;       // status.cc
  void log_bad_input(double now_s);      // status.cc
  // gateway_feed.cc: a message on a Sparkplug topic for the gateway input (false: not one),
  // and what the gateway input gives back (blocks, stale notices, rebirth requests).
  bool gateway_message(std::string_view topic, std::string_view payload, double now_s);
  void apply_gateway(sparkplug::GatewayOutput result, double now_s);

  // In dependency order: constructed top down, destroyed bottom up.
  std::unique_ptr<config::DaemonConfig> config_;
  mqtt::Options client_options_;         // from config_->broker, completed
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<alarm::StateStore> store_;
  std::unique_ptr<alarm::Outbox> outbox_;
  std::unique_ptr<service::BackgroundPredictor> predictor_;
  std::unique_ptr<service::Monitor> monitor_;
  // This start's installation id and run (installation.json), stamped on every event.
  wire::Origin origin_;
  // The outputs beside the native topics (Sparkplug B, the trip history), in the order they
  // are given each batch.
  std::vector<std::unique_ptr<service::Output>> outputs_;
  SparkplugOutput* sparkplug_ = nullptr;  // in outputs_ when the sparkplug section asks for it
  history::HistoryOutput* history_ = nullptr;  // in outputs_ once the history is open
  // Channels read from Sparkplug gateways (sparkplug section, channels with a "sparkplug"
  // source), on the main connection; null when there are none.
  std::unique_ptr<sparkplug::GatewayInput> gateway_;
  double gateway_logged_s_ = -1e300;      // the last log line of the gateway's problems
  std::uint64_t gateway_problems_ = 0;    // since that line

  // Held across publish() and the recording of its mid, and in on_delivered (which may run
  // on the network thread before publish() returns).
  std::mutex delivery_mutex_;
  std::map<int, std::uint64_t> in_flight_;  // mid -> event id
  // SUBACKs from the network thread, taken by the loop (a refused command subscription
  // raises daemon/commands).
  std::mutex suback_mutex_;
  std::vector<mqtt::SubscribeResult> subacks_;

  std::unique_ptr<mqtt::MqttClient> client_;  // last: its network thread uses the above

  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> reload_requested_{false};
  std::atomic<bool> connected_event_{false};    // set by on_connected, taken by the loop
  std::atomic<bool> disconnected_event_{false}; // set by on_disconnected, taken by the loop
  void take_subacks(std::vector<wire::OutMessage>& out);
  std::atomic<std::uint64_t> delivery_failures_{0};
  std::atomic<std::uint64_t> outbox_mark_failures_{0};
  Counters counters_;
  // What init() found to publish before the client ran (the removal of saved alarms
  // without a rule): handled at the start of run().
  std::vector<wire::OutMessage> start_out_;

  // The time: the source, and service time (monotonic, from the wall time at start) with the
  // wall clock's steps. The main loop, the timers and the monitor run on service time;
  // what is shown (outputs, published and saved times) is wall time.
  ClockSource clock_source_;
  std::optional<ServiceClock> clock_;
  bool clock_stepped_ = false;  // since the loop last republished the alarm states
  // The main loop's periodic work (service time s).
  double started_s_ = 0;
  TimerSet timers_;
  std::size_t tick_timer_ = 0, status_timer_ = 0, summary_timer_ = 0, watchdog_timer_ = 0, storage_timer_ = 0;
  // What the state directory could not do (storage.cc): each a problem of daemon/storage
  // until it works again.
  std::optional<std::string> state_save_problem_;   // the last save of the alarm states failed
  std::optional<std::string> state_load_problem_;   // the saved states could not be read at start
  std::optional<std::string> history_problem_;      // the history is configured but not open
  std::optional<std::string> history_write_problem_;  // the last trip could not be written
  history::HistoryCounters history_counters_;       // at the last check
  double history_retry_s_ = 0;
  std::string storage_logged_;                      // the problems last logged
  std::uint64_t watchdog_usec_ = 0;
  std::unique_ptr<WatchdogGuard> watchdog_;
  // The bad-input summary: what was counted at the last summary line.
  std::array<std::uint64_t, ingest::kRejectionCount> summarised_rejected_{};
  std::uint64_t summarised_dropped_ = 0;
  double last_summary_s_ = 0;
};

}  // namespace catenary::daemon
