// The monitoring pipeline: sensor messages in, estimates, predictions and alarms out. It has
// no threads, sockets, files or clock of its own: the caller passes each message with the
// time it was received (the wall clock live, the log's `t` in replay) and collects what is
// to be published, so live service and replay run exactly the same code.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/load_state.h"
#include "catenary/estimate/modal_state.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/ingest/ingestor.h"
#include "catenary/service/daemon_config.h"
#include "catenary/service/predictor.h"

namespace catenary::service {

// One message to publish; topics are full (prefix included).
struct OutMessage {
  std::string topic;
  std::string payload;
  bool retain = false;
  // Set on event/alarm transitions: they go through the durable outbox.
  std::optional<std::uint64_t> event_id;
};

struct MonitorCounters {
  std::uint64_t messages = 0;          // sensor and command messages handled
  std::uint64_t commands = 0;
  std::uint64_t commands_refused = 0;
  std::uint64_t predictions_submitted = 0;
  std::uint64_t predictions_applied = 0;
  std::uint64_t alarm_transitions = 0;
  std::uint64_t ticks = 0;
};

class Monitor {
 public:
  // The config must be valid (load_daemon_config); the predictor outlives the monitor.
  Monitor(const DaemonConfig& config, Predictor& predictor);

  // Alarm states and event ids saved by an earlier run; returns notes for the log.
  std::vector<std::string> restore_alarms(const alarm::EngineSnapshot& snapshot);
  void reserve_event_ids_through(std::uint64_t used_id);

  // The topic filters to subscribe to: the inputs and the commands.
  std::vector<std::string> subscriptions() const;

  // One message received at now_s (epoch s). Sensor data is decoded, checked and fed to the
  // estimators; commands (cmd/alarm/ack, cmd/alarm/shelve, cmd/alarm/unshelve) act on alarms.
  void on_message(std::string_view topic, std::string_view payload, double now_s,
                  std::vector<OutMessage>& out);

  // Periodic work: every publish interval of now_s it estimates, evaluates health and alarms,
  // submits predictions and applies finished ones. Call it at least that often.
  void tick(double now_s, std::vector<OutMessage>& out);

  // Takes a finished prediction, if any, without waiting for the next interval.
  void poll_predictions(double now_s, std::vector<OutMessage>& out);

  // The retained state of every alarm (start-up, after a reconnect without session).
  std::vector<OutMessage> alarm_states() const;
  alarm::EngineSnapshot alarm_snapshot() const { return engine_.snapshot(); }
  // True once when alarms changed since the last call: the caller saves the snapshot.
  bool take_alarms_changed();

  const MonitorCounters& counters() const { return counters_; }
  ingest::IngestCounters ingest_counters() const { return ingestor_.counters(); }
  const std::string& prefix() const { return config_.topic_prefix; }

 private:
  void feed_estimators(const ingest::Route& route, size_t new_samples);
  void on_command(std::string_view name, std::string_view payload, double now_s,
                  std::vector<OutMessage>& out);
  void estimate_and_publish(double now_s, std::vector<OutMessage>& out);
  std::optional<double> rotation_from_deflection();
  void evaluate_alarms(double now_s, std::vector<OutMessage>& out);
  void schedule_prediction(double now_s);
  void take_prediction(double now_s, std::vector<OutMessage>& out);
  void apply_prediction(const PredictionResult& result, double now_s, std::vector<OutMessage>& out);
  void emit(const std::vector<alarm::AlarmTransition>& transitions, std::vector<OutMessage>& out);
  void update_alarm(const alarm::AlarmId& id, double value, double now_s,
                    std::vector<OutMessage>& out, const std::string& detail = {});
  void publish(const std::string& suffix, const nlohmann::json& payload, bool retain,
               std::vector<OutMessage>& out) const;
  std::string topic(const std::string& suffix) const { return config_.topic_prefix + "/" + suffix; }

  const DaemonConfig& config_;
  Predictor& predictor_;
  ingest::Ingestor ingestor_;
  estimate::RotationTracker rotation_;
  std::vector<estimate::HarmonicEstimator> sheave_harmonics_;  // index k-1
  estimate::HarmonicEstimator drum_harmonics_;
  estimate::TensionEstimator tension_;
  estimate::EndStopDetector end_stop_;
  alarm::AlarmEngine engine_;
  estimate::SpectrumAnalyzer spectrum_;

  // Latest estimates (refreshed every tick).
  estimate::RotationState rotation_state_;
  std::vector<estimate::HarmonicEstimate> sheave_estimates_;
  estimate::HarmonicEstimate drum_estimate_;
  estimate::TensionEstimate tension_estimate_;
  estimate::EqualisationEstimate equalisation_;
  estimate::LoadStateEstimate load_;
  estimate::ModalState modal_;
  std::vector<ingest::ChannelHealth> health_;
  bool pressures_ok_ = false;                      // every cylinder's sensor healthy
  std::optional<double> spectrum_rotation_hz_;     // when the rotation came from a spectrum
  std::optional<double> payload_kg_;               // last payload message
  std::vector<double> measured_transverse_mm_;     // max |y| over the harmonic window, per k
  std::vector<std::optional<double>> transverse_last_t_s_;

  // Prediction bookkeeping.
  std::optional<PredictionResult> prediction_;
  std::optional<PredictionRequest> last_request_;
  std::optional<double> last_submit_s_;
  std::uint64_t next_sequence_ = 1;

  // The clock: the caller's, plus in event-clock mode the lead of the newest sample over it.
  double clock(double now_s) const { return now_s + lead_s_; }
  void observe_event_time(const ingest::Route& route, double now_s);
  double lead_s_ = 0;

  std::optional<double> start_s_;
  std::optional<double> last_tick_s_;
  bool alarms_changed_ = false;
  MonitorCounters counters_;
};

}  // namespace catenary::service
