// The monitoring pipeline: sensor messages in, estimates, predictions and alarms out. A thin
// orchestrator over the rooms that do the work (the wire format routes and encodes, the
// estimator set estimates, the alarm evaluator and engine decide, the prediction scheduler
// runs the model). It has no threads, sockets, files or clock of its own: the caller passes
// each message with the time it was received (live: the daemon's monotonic service time,
// daemon/service_clock.h, shown as wall time through set_wall_offset_s; the log's `t` in replay)
// and collects what is to be published, so live service and replay run exactly the same code.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/config/monitor_config.h"
#include "catenary/ingest/ingestor.h"
#include "catenary/service/alarm_evaluator.h"
#include "catenary/service/estimator_set.h"
#include "catenary/service/prediction_scheduler.h"
#include "catenary/service/predictor.h"
#include "catenary/wire/estimate_payloads.h"
#include "catenary/wire/message.h"
#include "catenary/wire/topic_map.h"
#include "catenary/wire/topics.h"

namespace catenary::service {

struct MonitorCounters {
  std::uint64_t messages = 0;          // sensor and command messages handled
  std::uint64_t commands = 0;
  std::uint64_t commands_refused = 0;
  std::uint64_t predictions_submitted = 0;
  std::uint64_t predictions_applied = 0;
  std::uint64_t alarm_transitions = 0;
  std::uint64_t ticks = 0;
  std::uint64_t forecasts_refused = 0;
};

// An active alarm's retained state is published again when its value moved by more than this
// share of its limit (5 %), at most every kValueRepublishS (10 s) per alarm.
inline constexpr double kValueRepublishShare = 0.05;
inline constexpr double kValueRepublishS = 10;

class Monitor {
 public:
  // The config must be valid (config::load_daemon_config); config and predictor outlive
  // the monitor.
  Monitor(const config::MonitorConfig& config, Predictor& predictor);

  // Alarm states and event ids saved by an earlier run; returns notes for the log.
  std::vector<std::string> restore_alarms(const alarm::EngineSnapshot& snapshot);
  // The alarms of that snapshot this configuration has no rule for (a state file of a larger
  // hoist) are taken out as a reload takes out the alarms it drops: a `removed` event each
  // and its retained state cleared (remove_alarms). After restore_alarms and the reservation
  // of the outbox's ids, so that the events get new ids.
  void remove_saved_alarms(const alarm::EngineSnapshot& snapshot, double wall_s, std::vector<wire::OutMessage>& out);
  // A reload: takes the windows of the monitor it replaces (ingest buffers, estimators, the
  // trips and latest result of the prediction scheduler, the clock's lead, the start) when
  // the inputs they were built from are unchanged (window_inputs.h). Returns empty when it
  // took them, else why not (this monitor keeps its fresh windows). `old` is left without
  // windows: only to be destroyed.
  std::string take_windows(Monitor& old);
  void reserve_event_ids_through(std::uint64_t used_id);
  // The alarms this monitor has that `other` has not (a reload's configuration dropped them).
  std::vector<alarm::AlarmId> alarms_not_in(const Monitor& other) const;
  // Takes these alarms out: a `removed` event on event/alarm for each, and its retained
  // alarm/<type>/<subject> state cleared (an empty retained message).
  void remove_alarms(const std::vector<alarm::AlarmId>& ids, double wall_s, std::vector<wire::OutMessage>& out);

  // The topic filters to subscribe to: the inputs and the commands.
  std::vector<std::string> subscriptions() const;

  // One message received at now_s (epoch s). Sensor data is decoded, checked and fed to the
  // estimators; commands (cmd/alarm/ack, cmd/alarm/shelve, cmd/alarm/unshelve) act on alarms
  // unless command_check.h refuses them. `retained`: the broker sent the message from its
  // retained store (MQTT's retain flag on delivery): a retained command is refused.
  void on_message(std::string_view topic, std::string_view payload, double now_s,
                  std::vector<wire::OutMessage>& out, bool retained = false);

  // A block of a channel from an input other than the native topics (a Sparkplug gateway,
  // docs/sparkplug.md), received at now_s (epoch s), in the channel's raw units (the channel
  // entry's scale and offset apply, as to its topic): checked and fed as on_message does.
  // False (and counted as that channel's rejection) when the block was refused.
  bool on_block(ingest::ChannelId channel, const ingest::SampleBlock& block, double now_s);
  // The channel's source is gone from event time t_s (a gateway's NDEATH or DDEATH, or the
  // connection to it lost): the channel is stale at once (Ingestor::mark_source_gone).
  void on_source_gone(ingest::ChannelId channel, double t_s, std::string reason);

  // A condition of the service itself (alarm daemon/<part>, e.g. "commands": the broker
  // refused the command subscription), present or clear at now_s, with why.
  void report_daemon_condition(const std::string& part, bool present, const std::string& detail, double now_s,
                               std::vector<wire::OutMessage>& out);

  // Periodic work: every publish interval of now_s it estimates, evaluates health and alarms,
  // submits predictions and applies finished ones. Call it at least that often.
  void tick(double now_s, std::vector<wire::OutMessage>& out);

  // What the outputs published in answer (service/output.h), read back: estimate/forecast
  // (the history's, after each trip) updates the forecast/rope-<k> alarms. Other messages are
  // ignored; a forecast that cannot be read is counted (forecasts_refused).
  void read_back(const std::vector<wire::OutMessage>& answers, double now_s, std::vector<wire::OutMessage>& out);

  // Takes a finished prediction, if any, without waiting for the next interval.
  void poll_predictions(double now_s, std::vector<wire::OutMessage>& out);

  // The retained state of every alarm (start-up, after a reconnect without session).
  std::vector<wire::OutMessage> alarm_states() const;
  // In the times shown (see set_wall_offset_s), as restore_alarms() takes them.
  alarm::EngineSnapshot alarm_snapshot() const;

  // Every absolute time the monitor shows (payloads, alarm_snapshot(), restore_alarms()) is
  // the caller's clock plus offset_s; the clock it is given and decides on is unchanged.
  // Live: the daemon runs it on monotonic service time and sets the sum of the wall clock's
  // steps here (daemon/service_clock.h), so delays, shelves and staleness keep their true
  // durations while what is published follows the wall clock. Replay: 0, event time as is.
  // A change counts as a change of the alarms (take_alarms_changed: the saved states show
  // times too); the caller publishes alarm_states() again, as they are now shown.
  void set_wall_offset_s(double offset_s) {
    if (offset_s != wall_offset_s_) alarms_changed_ = true;
    wall_offset_s_ = offset_s;
  }
  // True once when alarms changed since the last call: the caller saves the snapshot.
  bool take_alarms_changed();

  const MonitorCounters& counters() const { return counters_; }
  // The transport's drops so far (the MQTT client's counters), for estimate/health: the
  // messages that never reached on_message(). The caller sets them before each tick().
  void set_client_drops(const wire::ClientDrops& drops) { client_drops_ = drops; }
  ingest::IngestCounters ingest_counters() const { return ingestor_.counters(); }
  const wire::Topics& topics() const { return topics_; }

 private:
  void on_command(std::string_view name, std::string_view payload, double now_s, bool retained,
                  std::vector<wire::OutMessage>& out);
  void publish_estimates(const Estimates& estimates, double now_s, std::vector<wire::OutMessage>& out);
  void take_prediction(double now_s, std::vector<wire::OutMessage>& out);
  // daemon/<part> at clock time now_s.
  void update_daemon_condition(const std::string& part, bool present, const std::string& detail, double now_s,
                               std::vector<wire::OutMessage>& out);
  // daemon/predictor: the model run under way against kPredictorStuckIntervals intervals.
  void report_predictor(double now_s, std::vector<wire::OutMessage>& out);
  void apply_prediction(const PredictionResult& result, double now_s, std::vector<wire::OutMessage>& out);
  void emit(const std::vector<alarm::AlarmTransition>& transitions, std::vector<wire::OutMessage>& out);
  void publish(wire::Kind kind, std::string path, const nlohmann::json& payload,
               std::vector<wire::OutMessage>& out) const;
  // A payload already written as text (wire/estimate_payloads.h).
  void publish(wire::Kind kind, std::string path, std::string payload, std::vector<wire::OutMessage>& out) const;

  // The clock: the caller's, plus in event-clock mode the lead of the newest sample over it.
  double clock(double now_s) const { return now_s + lead_s_; }
  // A time of that clock as it is shown (set_wall_offset_s).
  double shown(double now_s) const { return now_s + wall_offset_s_; }
  std::string state_payload(const alarm::AlarmState& s) const;
  void republish_moved_values(const std::vector<alarm::AlarmId>& published, double now_s,
                              std::vector<wire::OutMessage>& out);
  struct PublishedValue {
    std::optional<double> value;
    double t_s = 0;
  };
  std::map<alarm::AlarmId, PublishedValue> published_values_;  // the value each state last carried
  void observe_event_time(const wire::Route& route, double now_s);

  const config::MonitorConfig& config_;
  wire::Topics topics_;
  wire::TopicMap topic_map_;
  ingest::Ingestor ingestor_;
  EstimatorSet estimators_;
  alarm::AlarmEngine engine_;
  AlarmEvaluator evaluator_;         // updates engine_
  PredictionScheduler scheduler_;

  double lead_s_ = 0;
  double wall_offset_s_ = 0;
  std::optional<double> start_s_;
  std::optional<double> last_tick_s_;
  bool alarms_changed_ = false;
  // Per alarm, the id of the transition that began its current episode (command_check.h).
  std::map<alarm::AlarmId, std::uint64_t> episode_first_id_;
  MonitorCounters counters_;
  wire::ClientDrops client_drops_;
};

}  // namespace catenary::service
