#include "catenary/service/monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "catenary/alarm/time_shift.h"
#include "catenary/json/text.h"
#include "catenary/service/command_check.h"
#include "catenary/service/window_inputs.h"
#include "catenary/wire/alarm_payloads.h"
#include "catenary/wire/command.h"
#include "catenary/wire/estimate_payloads.h"
#include "catenary/wire/forecast_payload.h"
#include "catenary/wire/message_ingest.h"
#include "catenary/wire/prediction_payloads.h"

namespace catenary::service {

namespace {

using ingest::ChannelKind;
using wire::Kind;

wire::TopicMap build_topics(const config::MonitorConfig& c) {
  // load_daemon_config() has built this map once already, so it cannot fail here.
  std::string error;
  return *wire::TopicMap::build(c.topics, &error);
}


}  // namespace

Monitor::Monitor(const config::MonitorConfig& config, Predictor& predictor)
    : config_(config),
      topics_(config.topic_prefix),
      topic_map_(build_topics(config)),
      ingestor_(topic_map_.conversions(), config.buffers),
      estimators_(config),
      engine_(config.rules),
      evaluator_(config, engine_),
      scheduler_(config, predictor) {}

std::vector<std::string> Monitor::restore_alarms(const alarm::EngineSnapshot& snapshot) {
  return engine_.restore(alarm::shifted(snapshot, -wall_offset_s_));
}

alarm::EngineSnapshot Monitor::alarm_snapshot() const { return alarm::shifted(engine_.snapshot(), wall_offset_s_); }

std::string Monitor::state_payload(const alarm::AlarmState& s) const {
  return wire::state_payload(alarm::shifted(s, wall_offset_s_), alarm::shifted(evaluator_.marks(s.id), wall_offset_s_));
}

void Monitor::remove_saved_alarms(const alarm::EngineSnapshot& snapshot, double wall_s,
                                  std::vector<wire::OutMessage>& out) {
  // The snapshot is as shown (wall time), as restore_alarms takes it.
  emit(engine_.remove_unconfigured(alarm::shifted(snapshot, -wall_offset_s_), clock(wall_s)), out);
}

std::string Monitor::take_windows(Monitor& old) {
  if (std::string why = window_inputs_change(old.config_, config_); !why.empty()) return why;
  // The topic map is this monitor's own, built from equal inputs: the same slots.
  ingestor_ = std::move(old.ingestor_);
  estimators_.take_windows(std::move(old.estimators_));
  scheduler_.take_state(std::move(old.scheduler_));
  // The buffers hold event times: in event-clock mode the clock's lead goes with them.
  lead_s_ = old.lead_s_;
  start_s_ = old.start_s_;
  last_tick_s_ = old.last_tick_s_;
  counters_ = old.counters_;
  return {};
}

void Monitor::reserve_event_ids_through(std::uint64_t id) { engine_.reserve_event_ids_through(id); }

std::vector<alarm::AlarmId> Monitor::alarms_not_in(const Monitor& other) const {
  std::vector<alarm::AlarmId> out;
  engine_.for_each_state([&](const alarm::AlarmState& s) {
    if (!other.engine_.has(s.id)) out.push_back(s.id);
  });
  return out;
}

void Monitor::remove_alarms(const std::vector<alarm::AlarmId>& ids, double wall_s, std::vector<wire::OutMessage>& out) {
  const double now_s = clock(wall_s);
  std::vector<alarm::AlarmTransition> gone;
  for (const alarm::AlarmId& id : ids) {
    if (auto t = engine_.remove(id, now_s)) gone.push_back(std::move(*t));
    episode_first_id_.erase(id);
    published_values_.erase(id);
  }
  emit(gone, out);
}

std::vector<std::string> Monitor::subscriptions() const {
  std::vector<std::string> filters;
  for (const auto& route : topic_map_.routes()) filters.push_back(route.topic);
  filters.push_back(topics_.command_filter());
  std::sort(filters.begin(), filters.end());
  filters.erase(std::unique(filters.begin(), filters.end()), filters.end());
  return filters;
}

bool Monitor::take_alarms_changed() {
  const bool changed = alarms_changed_;
  alarms_changed_ = false;
  return changed;
}

void Monitor::publish(Kind kind, std::string path, const nlohmann::json& payload,
                      std::vector<wire::OutMessage>& out) const {
  out.push_back({kind, std::move(path), json::dump_payload(payload), std::nullopt});
}

void Monitor::publish(Kind kind, std::string path, std::string payload, std::vector<wire::OutMessage>& out) const {
  out.push_back({kind, std::move(path), std::move(payload), std::nullopt});
}

void Monitor::read_back(const std::vector<wire::OutMessage>& answers, double wall_s, std::vector<wire::OutMessage>& out) {
  const double now_s = clock(wall_s);
  for (const wire::OutMessage& m : answers) {
    if (m.kind != Kind::kEstimate || m.path != wire::kForecastPath) continue;
    std::string why;
    const auto forecast = wire::decode_forecast(m.payload, &why);
    if (!forecast) {
      ++counters_.forecasts_refused;
      continue;
    }
    evaluator_.evaluate_forecast(*forecast, now_s, [&](std::vector<alarm::AlarmTransition>&& t) { emit(t, out); });
  }
}

void Monitor::on_message(std::string_view topic, std::string_view payload, double wall_s,
                         std::vector<wire::OutMessage>& out, bool retained) {
  const double now_s = clock(wall_s);
  ++counters_.messages;
  if (!start_s_) start_s_ = now_s;
  if (const auto name = topics_.command_name(topic)) {
    on_command(*name, payload, now_s, retained, out);
    return;
  }
  const wire::MessageOutcome outcome = wire::ingest_message(topic_map_, ingestor_, topic, payload, now_s, config_.decode);
  if (outcome.accepted && outcome.route) {
    const wire::Route& route = *outcome.route;
    estimators_.feed(route.channel, ingestor_.buffer(route.slot), outcome.push.samples,
                     config_.health.of(route.channel.kind));
    if (config_.event_clock) observe_event_time(route, wall_s);
  }
}

bool Monitor::on_block(ingest::ChannelId channel, const ingest::SampleBlock& block, double wall_s) {
  const double now_s = clock(wall_s);
  ++counters_.messages;
  if (!start_s_) start_s_ = now_s;
  const wire::Route* route = topic_map_.find(channel);
  if (!route) return false;  // every channel of the hoist has a route: not reached
  const ingest::PushOutcome push = ingestor_.push(route->slot, block, now_s);
  if (!push.accepted) return false;
  estimators_.feed(route->channel, ingestor_.buffer(route->slot), push.samples, config_.health.of(route->channel.kind));
  if (config_.event_clock) observe_event_time(*route, wall_s);
  return true;
}

void Monitor::on_source_gone(ingest::ChannelId channel, double t_s, std::string reason) {
  if (const wire::Route* route = topic_map_.find(channel))
    ingestor_.mark_source_gone(route->slot, clock(t_s), std::move(reason));
}

// Event-clock mode: the lead only grows, and a block is never more than the buffer's
// max_future_s ahead of the clock (later ones are refused), so one bad clock cannot run away.
void Monitor::observe_event_time(const wire::Route& route, double wall_s) {
  const auto latest = ingestor_.buffer(route.slot).latest_time_s();
  if (latest && *latest - wall_s > lead_s_) lead_s_ = *latest - wall_s;
}

void Monitor::on_command(std::string_view name, std::string_view payload, double now_s, bool retained,
                         std::vector<wire::OutMessage>& out) {
  ++counters_.commands;
  const wire::ParsedCommand parsed = wire::parse_command(name, payload);
  auto refuse = [&](const std::string& why) {
    ++counters_.commands_refused;
    publish(Kind::kReply, std::string(wire::kCommandReplyPath), wire::command_refused_json(name, shown(now_s), parsed.alarm, why),
            out);
  };
  // A retained command would act again at every connection: an operator's command is an
  // event, never a state.
  if (retained)
    return refuse("retained command refused: commands are events, publish them with retain off (and clear the "
                  "retained message with an empty retained publish on this topic)");
  if (!parsed.command) return refuse(parsed.refusal);
  const wire::AlarmCommand& c = *parsed.command;
  {
    // A command's "t" and "since" are times as shown: checked against the shown state and clock.
    std::optional<alarm::AlarmState> shown_state;
    if (const alarm::AlarmState* s = engine_.find(c.alarm)) shown_state = alarm::shifted(*s, wall_offset_s_);
    CommandTarget target{shown_state ? &*shown_state : nullptr, std::nullopt};
    if (const auto it = episode_first_id_.find(c.alarm); it != episode_first_id_.end()) target.episode_first_id = it->second;
    if (std::string why = command_refusal(c, target, shown(now_s), config_.commands); !why.empty()) return refuse(why);
  }
  alarm::CommandResult result;
  switch (c.verb) {
    case wire::CommandVerb::kAck: result = engine_.acknowledge(c.alarm, now_s, c.by); break;
    case wire::CommandVerb::kUnshelve: result = engine_.unshelve(c.alarm, now_s, c.by); break;
    case wire::CommandVerb::kShelve: result = engine_.shelve(c.alarm, now_s + c.duration_s, now_s, c.by); break;
  }
  if (!result.ok) return refuse(result.reason);
  publish(Kind::kReply, std::string(wire::kCommandReplyPath), wire::command_accepted_json(name, shown(now_s), c), out);
  emit(result.transitions, out);
}

// Each transition on event/alarm (numbered, durable), then the alarm's state as it is now.
void Monitor::emit(const std::vector<alarm::AlarmTransition>& transitions, std::vector<wire::OutMessage>& out) {
  auto active = [](alarm::IsaState s) { return s == alarm::IsaState::kUnackActive || s == alarm::IsaState::kAckActive; };
  for (const alarm::AlarmTransition& t : transitions) {
    ++counters_.alarm_transitions;
    if (active(t.to) && !active(t.from)) episode_first_id_[t.id] = t.event_id;
    alarms_changed_ = true;
    const alarm::AlarmMarks marks = alarm::shifted(evaluator_.marks(t.id), wall_offset_s_);
    out.push_back({Kind::kAlarmEvent, std::string(wire::kAlarmEventPath),
                   wire::transition_payload(alarm::shifted(t, wall_offset_s_), marks), t.event_id});
    if (const alarm::AlarmState* s = engine_.find(t.id))
      out.push_back({Kind::kAlarmState, wire::alarm_state_path(t.id), state_payload(*s), std::nullopt});
    else  // removed: its retained state is cleared
      out.push_back({Kind::kAlarmState, wire::alarm_state_path(t.id), std::string(), std::nullopt});
  }
}

void Monitor::report_daemon_condition(const std::string& part, bool present, const std::string& detail, double wall_s,
                                      std::vector<wire::OutMessage>& out) {
  update_daemon_condition(part, present, detail, clock(wall_s), out);
}

void Monitor::report_predictor(double now_s, std::vector<wire::OutMessage>& out) {
  const PredictorVerdict v = scheduler_.predictor_verdict(now_s);
  const double limit_s = kPredictorStuckIntervals * config_.prediction.interval_s;
  char detail[256];
  if (v.stuck)
    std::snprintf(detail, sizeof detail,
                  "the model run under way has lasted %.0f s, more than %g prediction intervals (%.0f s): the "
                  "prediction worker is hung or the model is far too slow for this machine; no new predictions",
                  *v.running_s, kPredictorStuckIntervals, limit_s);
  else if (v.last_run_s)
    std::snprintf(detail, sizeof detail, "model runs complete (the last took %.1f s; limit %.0f s)", *v.last_run_s, limit_s);
  else
    std::snprintf(detail, sizeof detail, "no model run has completed yet (limit %.0f s)", limit_s);
  update_daemon_condition("predictor", v.stuck, detail, now_s, out);
}

void Monitor::update_daemon_condition(const std::string& part, bool present, const std::string& detail, double now_s,
                                      std::vector<wire::OutMessage>& out) {
  const alarm::AlarmId id = alarm::daemon_id(part);
  if (!engine_.has(id)) return;
  const alarm::OperatingContext ctx{estimators_.current().operating_state};
  emit(engine_.update(id, present ? 1.0 : 0.0, now_s, ctx, detail), out);
}

std::vector<wire::OutMessage> Monitor::alarm_states() const {
  std::vector<wire::OutMessage> out;
  for (const alarm::AlarmState& s : engine_.all_states())
    out.push_back({Kind::kAlarmState, wire::alarm_state_path(s.id), state_payload(s),
                   std::nullopt});
  return out;
}

void Monitor::tick(double wall_s, std::vector<wire::OutMessage>& out) {
  const double now_s = clock(wall_s);
  if (!start_s_) start_s_ = now_s;
  take_prediction(now_s, out);
  if (last_tick_s_ && now_s - *last_tick_s_ < config_.estimation.publish_interval_s) return;
  last_tick_s_ = now_s;
  ++counters_.ticks;
  const Estimates& e = estimators_.refresh(now_s, ingestor_);
  publish_estimates(e, now_s, out);
  std::vector<alarm::AlarmId> published;  // states the transitions published
  evaluator_.evaluate(e, {scheduler_.latest(), scheduler_.last_submit_s()}, now_s, *start_s_,
                      [&](std::vector<alarm::AlarmTransition>&& t) {
                        for (const auto& tr : t) published.push_back(tr.id);
                        emit(t, out);
                      });
  const std::size_t before_predictor = out.size();
  report_predictor(now_s, out);
  if (out.size() > before_predictor) published.push_back(alarm::daemon_id("predictor"));
  // A mark (degraded, held) that changed without a transition: the retained state again.
  for (const alarm::AlarmId& id : evaluator_.take_marks_changed()) {
    if (std::find(published.begin(), published.end(), id) != published.end()) continue;
    if (const alarm::AlarmState* s = engine_.find(id))
      out.push_back({Kind::kAlarmState, wire::alarm_state_path(id), state_payload(*s),
                     std::nullopt});
    published.push_back(id);
  }
  republish_moved_values(published, now_s, out);
  if (scheduler_.schedule(e, now_s)) ++counters_.predictions_submitted;
  take_prediction(now_s, out);
}

// An active alarm's retained state follows its value: published again when the value has
// moved by more than kValueRepublishShare of the limit since the state last published, at
// most every kValueRepublishS. Otherwise the state shows the value of its last transition
// (an amplitude alarm raised at 495 mm keeps saying 495 mm while the collision message of
// the same catenary, decided later, quotes 205 mm): one alarm, one current value.
void Monitor::republish_moved_values(const std::vector<alarm::AlarmId>& published, double now_s,
                                     std::vector<wire::OutMessage>& out) {
  engine_.for_each_state([&](const alarm::AlarmState& s) {
    auto& last = published_values_[s.id];
    const bool just_published = std::find(published.begin(), published.end(), s.id) != published.end();
    if (just_published || !s.active || !s.value || !last.value) {
      if (just_published || !last.value) last = {s.value, now_s};
      return;
    }
    const double moved = std::abs(*s.value - *last.value);
    if (moved <= kValueRepublishShare * std::max(std::abs(s.limit), 1e-12) || now_s - last.t_s < kValueRepublishS) return;
    out.push_back({Kind::kAlarmState, wire::alarm_state_path(s.id), state_payload(s),
                   std::nullopt});
    last = {s.value, now_s};
  });
}

void Monitor::poll_predictions(double wall_s, std::vector<wire::OutMessage>& out) { take_prediction(clock(wall_s), out); }

void Monitor::take_prediction(double now_s, std::vector<wire::OutMessage>& out) {
  if (auto result = scheduler_.take(now_s)) apply_prediction(*result, now_s, out);
}

void Monitor::publish_estimates(const Estimates& e, double now_s, std::vector<wire::OutMessage>& out) {
  const int n = config_.hoist.rope_count();
  const wire::OperatingStateView state{alarm::operating_state_name(e.operating_state), to_string(e.state_source),
                                       e.degraded, &e.fallback};
  publish(Kind::kEstimate, std::string(wire::kRotationPath),
          wire::rotation_json(e.rotation, e.state_source == StateSource::kSpeed, state), out);
  const std::optional<model::Load> load = e.load.valid ? std::optional(e.load.load) : std::nullopt;
  for (const estimate::Trip& trip : e.completed_trips)
    publish(Kind::kTrip, std::string(wire::kTripEventPath), wire::trip_json(trip, load), out);
  const double limit_mm = config_.hoist.groove_deflection_limit_m * 1e3;
  for (int k = 0; k <= n; ++k) {
    const auto& h = k == 0 ? e.drum : e.sheaves[static_cast<size_t>(k - 1)];
    publish(Kind::kEstimate, wire::groove_estimate_path(k), wire::groove_json(h, shown(now_s), limit_mm), out);
  }
  publish(Kind::kEstimate, std::string(wire::kTensionPath), wire::tension_json(e.tension, e.load, e.equalisation), out);
  for (const auto& cat : e.modal.catenaries)
    publish(Kind::kEstimate, wire::modal_estimate_path(cat.catenary), wire::modal_json(e.modal, cat, shown(now_s)), out);
  if (config_.topics.catenary_transverse) {
    for (int k = 1; k <= n; ++k) {
      const size_t i = static_cast<size_t>(k - 1);
      publish(Kind::kEstimate, wire::transverse_estimate_path(k),
              wire::transverse_json(shown(now_s), e.transverse_current[i], e.measured_transverse_mm[i], config_.estimation.harmonics.window_s),
              out);
    }
  }

  std::vector<wire::HealthProblemLine> problems;
  for (const auto& h : e.health)
    for (const auto& p : h.problems)
      if (!(ingest::is_optional_input(h.channel.kind) && p.kind == ingest::HealthProblemKind::kNeverReceived))
        problems.push_back({h.name, p.message});
  publish(Kind::kEstimate, std::string(wire::kHealthPath),
          wire::health_json(ingestor_.counters(), problems, shown(now_s), counters_.predictions_applied,
                            counters_.alarm_transitions, {e.refused_samples, e.last_refusal}, client_drops_),
          out);
}

void Monitor::apply_prediction(const PredictionResult& result, double now_s, std::vector<wire::OutMessage>& out) {
  ++counters_.predictions_applied;
  const double spacing_mm = config_.hoist.clear_spacing_m * 1e3;
  const PredictionRequest* request = scheduler_.last_request();
  for (const auto& c : result.catenaries) {
    wire::CatenaryPredictionPayload p;
    p.sequence = result.sequence;
    p.state_t_s = result.t_s;
    p.ok = c.ok;
    p.message = c.message;
    p.max_amplitude_mm = c.max_amplitude_m * 1e3;
    p.imbalance_at_max = c.imbalance_at_max;
    p.time_of_max_s = c.time_of_max_s;
    p.dominant_hz = c.dominant_hz;
    p.f1_hz_at_max = c.f1_hz_at_max;
    p.runs = c.runs;
    if (c.ok) p.phase_of_max = model::phase_name(c.phase_of_max);
    if (request && request->sequence == result.sequence) {
      for (const auto& in : request->catenaries) {
        if (in.catenary != c.catenary) continue;
        p.imbalance_min = in.imbalance_min;
        p.imbalance_max = in.imbalance_max;
      }
      const std::vector<PredictionTrip> trips = prediction_trips(*request);
      if (c.ok && size_t(c.trip_index) < trips.size()) {
        const PredictionTrip& t = trips[size_t(c.trip_index)];
        p.trip = wire::PredictedTripPayload{c.trip_index, int(trips.size()), to_string(t.source), t.name,
                                            t.trip, t.load, t.payload_kg};
      }
    }
    publish(Kind::kPrediction, wire::prediction_path(c.catenary), wire::prediction_json(p, shown(now_s)), out);
  }
  for (size_t i = 0; i + 1 < result.catenaries.size(); ++i) {
    const double sum = (result.catenaries[i].max_amplitude_m + result.catenaries[i + 1].max_amplitude_m) * 1e3;
    publish(Kind::kPrediction, wire::collision_prediction_path(int(i) + 1),
            wire::collision_prediction_json(sum, spacing_mm, shown(now_s)), out);
  }
  if (result.advisory && request && request->advisory) {
    const AdvisoryRequest& a = *request->advisory;
    wire::AdvisoryPayload p;
    p.sequence = result.sequence;
    p.state_t_s = result.t_s;
    p.present_speed_m_per_s = a.present_speed_m_per_s;
    p.clear_spacing_mm = spacing_mm;
    p.collision_warning_pct = a.collision_warning_fraction * 100;
    p.amplitude_warning_mm = a.amplitude_warning_m * 1e3;
    for (const auto& in : request->catenaries) p.catenaries.push_back(in.catenary);
    publish(Kind::kPrediction, std::string(wire::kAdvisoryPath), wire::advisory_json(p, *result.advisory, shown(now_s)), out);
  }
}

}  // namespace catenary::service
