#include "catenary/service/monitor.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "catenary/alarm/alarm_json.h"
#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/ingest/message_ingest.h"
#include "catenary/model/natural_frequencies.h"
#include "catenary/model/tension.h"

namespace catenary::service {

namespace {

using ingest::ChannelKind;
using nlohmann::json;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// A speed older than this (clock time) no longer tells the operating state.
constexpr double kRotationStaleS = 3.0;

ingest::TopicMap build_topics(const DaemonConfig& c) {
  // load_daemon_config() has built this map once already, so it cannot fail here.
  std::string error;
  return *ingest::TopicMap::build(c.topics, &error);
}

alarm::OperatingState to_alarm_state(const estimate::RotationState& r, double now_s) {
  if (!r.valid || now_s - r.t_s > kRotationStaleS) return alarm::OperatingState::kUnknown;
  switch (r.state) {
    case estimate::OperatingState::kStopped: return alarm::OperatingState::kStopped;
    case estimate::OperatingState::kAccelerating: return alarm::OperatingState::kAccelerating;
    case estimate::OperatingState::kSteady: return alarm::OperatingState::kSteady;
    case estimate::OperatingState::kDecelerating: return alarm::OperatingState::kDecelerating;
  }
  return alarm::OperatingState::kUnknown;
}

// Inputs that a hoist may not have: their absence is not a sensor fault.
bool optional_input(ChannelKind kind) {
  return kind == ChannelKind::kWinderPosition || kind == ChannelKind::kWinderPayload ||
         kind == ChannelKind::kCatenaryTransverse;
}

json number(double v) { return alarm::number_or_null(v); }

json harmonics_json(const estimate::HarmonicEstimate& e) {
  json list = json::array();
  for (const auto& h : e.harmonics)
    list.push_back({{"n", h.order}, {"amplitude_mm", number(h.amplitude_mm)},
                    {"phase_deg", number(h.phase_rad * kRadToDeg)}});
  return {{"valid", e.valid},
          {"reason", e.reason},
          {"source", estimate::to_string(e.angle_source)},
          {"deflection_amplitude_mm", e.deflection.valid ? number(e.deflection.amplitude_mm) : json()},
          {"rotation_hz", number(e.rotation_hz)},
          {"turns", number(e.turns)},
          {"residual_rms_mm", number(e.residual_rms_mm)},
          {"samples", e.sample_count},
          {"harmonics", list}};
}

// Groove harmonics for the model (SI), leaving out the negligible ones.
std::vector<model::Harmonic> model_harmonics(const estimate::HarmonicEstimate& e, double min_mm) {
  std::vector<model::Harmonic> out;
  if (!e.valid) return out;
  for (const auto& h : e.harmonics)
    if (h.amplitude_mm >= min_mm) out.push_back({h.order, h.amplitude_mm * 1e-3, h.phase_rad});
  return out;
}

}  // namespace

Monitor::Monitor(const DaemonConfig& config, Predictor& predictor)
    : config_(config),
      predictor_(predictor),
      ingestor_(build_topics(config), config.buffers),
      rotation_(config.estimation.rotation),
      drum_harmonics_(config.estimation.harmonics),
      tension_(config.estimation.tension),
      end_stop_(static_cast<size_t>(config.hoist.rope_count()), config.estimation.end_stop),
      engine_(config.rules) {
  const size_t n = static_cast<size_t>(config.hoist.rope_count());
  for (size_t k = 0; k < n; ++k) sheave_harmonics_.emplace_back(config.estimation.harmonics);
  sheave_estimates_.resize(n);
  measured_transverse_mm_.assign(n, 0.0);
  transverse_last_t_s_.assign(n, std::nullopt);
}

std::vector<std::string> Monitor::restore_alarms(const alarm::EngineSnapshot& snapshot) {
  return engine_.restore(snapshot);
}

void Monitor::reserve_event_ids_through(std::uint64_t id) { engine_.reserve_event_ids_through(id); }

std::vector<std::string> Monitor::subscriptions() const {
  std::vector<std::string> filters;
  for (const auto& route : ingestor_.topics().routes()) filters.push_back(route.topic);
  filters.push_back(topic("cmd/#"));
  std::sort(filters.begin(), filters.end());
  filters.erase(std::unique(filters.begin(), filters.end()), filters.end());
  return filters;
}

bool Monitor::take_alarms_changed() {
  const bool changed = alarms_changed_;
  alarms_changed_ = false;
  return changed;
}

void Monitor::publish(const std::string& suffix, const json& payload, bool retain,
                      std::vector<OutMessage>& out) const {
  out.push_back({topic(suffix), alarm::dump_payload(payload), retain, std::nullopt});
}

void Monitor::on_message(std::string_view t, std::string_view payload, double wall_s,
                         std::vector<OutMessage>& out) {
  const double now_s = clock(wall_s);
  ++counters_.messages;
  if (!start_s_) start_s_ = now_s;
  const std::string cmd_prefix = config_.topic_prefix + "/cmd/";
  if (t.substr(0, cmd_prefix.size()) == cmd_prefix) {
    on_command(t.substr(cmd_prefix.size()), payload, now_s, out);
    return;
  }
  const ingest::MessageOutcome outcome =
      ingest::ingest_message(ingestor_, t, payload, now_s, config_.decode);
  if (outcome.accepted && outcome.route) {
    feed_estimators(*outcome.route, outcome.push.samples);
    if (config_.event_clock) observe_event_time(*outcome.route, wall_s);
  }
}

// Event-clock mode: the lead only grows, and a block is never more than the buffer's
// max_future_s ahead of the clock (later ones are refused), so one bad clock cannot run away.
void Monitor::observe_event_time(const ingest::Route& route, double wall_s) {
  const auto latest = ingestor_.buffer(route.slot).latest_time_s();
  if (latest && *latest - wall_s > lead_s_) lead_s_ = *latest - wall_s;
}

// Hands the samples just stored for a channel to its estimator, run by run of present
// values (a null sample breaks the run; the estimators see only real samples).
void Monitor::feed_estimators(const ingest::Route& route, size_t new_samples) {
  const auto& samples = ingestor_.buffer(route.slot).samples();
  new_samples = std::min(new_samples, samples.size());
  // A value outside the channel kind's physical range (sensor health flags it) is no
  // measurement: it never reaches an estimator.
  const ingest::KindHealthOptions& range = config_.health.of(route.channel.kind);
  const size_t first = samples.size() - new_samples;
  std::vector<double> run;
  double run_t0 = 0, run_dt = 0;
  auto flush = [&] {
    if (run.empty()) return;
    const int k = route.channel.index;
    switch (route.channel.kind) {
      case ChannelKind::kWinderSpeed: rotation_.push_speed(run_t0, run_dt, run); break;
      case ChannelKind::kWinderPosition: rotation_.push_position(run_t0, run_dt, run); break;
      case ChannelKind::kSheaveDeflection:
        sheave_harmonics_[static_cast<size_t>(k - 1)].push(run_t0, run_dt, run);
        break;
      case ChannelKind::kDrumDeflection: drum_harmonics_.push(run_t0, run_dt, run); break;
      case ChannelKind::kEqualizerPressure:
        tension_.push_pressure(static_cast<size_t>(k - 1), run_t0, run_dt, run);
        break;
      case ChannelKind::kWinderPayload: payload_kg_ = run.back(); break;
      case ChannelKind::kCatenaryTransverse: {
        const size_t i = static_cast<size_t>(k - 1);
        for (double y : run) measured_transverse_mm_[i] = std::max(measured_transverse_mm_[i], std::abs(y));
        transverse_last_t_s_[i] = run_t0 + run_dt * double(run.size() - 1);
        break;
      }
    }
    run.clear();
  };
  for (size_t i = first; i < samples.size(); ++i) {
    const ingest::Sample& s = samples[i];
    if (!s.value || *s.value < range.min_value || *s.value > range.max_value) {
      flush();
      continue;
    }
    if (run.empty()) {
      run_t0 = s.t_s;
      run_dt = (i + 1 < samples.size()) ? samples[i + 1].t_s - s.t_s : run_dt;
    } else if (run.size() == 1) {
      run_dt = s.t_s - run_t0;
    }
    run.push_back(*s.value);
  }
  flush();
}

void Monitor::on_command(std::string_view name, std::string_view payload, double now_s,
                         std::vector<OutMessage>& out) {
  ++counters_.commands;
  json reply = {{"command", std::string(name)}, {"t", number(now_s)}};
  auto refuse = [&](const std::string& why) {
    ++counters_.commands_refused;
    reply["ok"] = false;
    reply["reason"] = why;
    publish("event/command", reply, false, out);
  };
  if (name != "alarm/ack" && name != "alarm/shelve" && name != "alarm/unshelve")
    return refuse("unknown command (known: alarm/ack, alarm/shelve, alarm/unshelve)");
  if (payload.size() > 4096) return refuse("payload larger than 4096 bytes");
  const json doc = json::parse(payload, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return refuse("payload is not a JSON object");
  const auto alarm_it = doc.find("alarm");
  if (alarm_it == doc.end() || !alarm_it->is_string())
    return refuse("\"alarm\" must name the alarm as \"<type>/<subject>\"");
  std::string error;
  const auto id = alarm::parse_id(alarm_it->get<std::string>(), &error);
  if (!id) return refuse(error);
  reply["alarm"] = id->text();
  std::string who = "operator";
  if (const auto by = doc.find("by"); by != doc.end()) {
    if (!by->is_string() || by->get<std::string>().size() > 64) return refuse("\"by\" must be a short string");
    who = by->get<std::string>();
  }
  alarm::CommandResult result;
  if (name == "alarm/ack") {
    result = engine_.acknowledge(*id, now_s, who);
  } else if (name == "alarm/unshelve") {
    result = engine_.unshelve(*id, now_s, who);
  } else {
    const auto d = doc.find("duration_s");
    if (d == doc.end() || !d->is_number() || !std::isfinite(d->get<double>()) || d->get<double>() <= 0)
      return refuse("\"duration_s\" must be a number of seconds > 0");
    result = engine_.shelve(*id, now_s + d->get<double>(), now_s, who);
  }
  if (!result.ok) return refuse(result.reason);
  reply["ok"] = true;
  reply["by"] = who;
  publish("event/command", reply, false, out);
  emit(result.transitions, out);
}

void Monitor::emit(const std::vector<alarm::AlarmTransition>& transitions,
                   std::vector<OutMessage>& out) {
  for (const alarm::AlarmTransition& t : transitions) {
    ++counters_.alarm_transitions;
    alarms_changed_ = true;
    out.push_back({topic(alarm::kEventTopic), alarm::transition_payload(t), false, t.event_id});
    if (const alarm::AlarmState* s = engine_.find(t.id))
      out.push_back({topic(t.id.topic_suffix()), alarm::state_payload(*s), true, std::nullopt});
  }
}

void Monitor::update_alarm(const alarm::AlarmId& id, double value, double now_s,
                           std::vector<OutMessage>& out, const std::string& detail) {
  if (!engine_.has(id)) return;
  const alarm::OperatingContext ctx{to_alarm_state(rotation_state_, now_s)};
  emit(engine_.update(id, value, now_s, ctx, detail), out);
}

std::vector<OutMessage> Monitor::alarm_states() const {
  std::vector<OutMessage> out;
  for (const alarm::AlarmState& s : engine_.all_states())
    out.push_back({topic(s.id.topic_suffix()), alarm::state_payload(s), true, std::nullopt});
  return out;
}

void Monitor::tick(double wall_s, std::vector<OutMessage>& out) {
  const double now_s = clock(wall_s);
  if (!start_s_) start_s_ = now_s;
  take_prediction(now_s, out);
  if (last_tick_s_ && now_s - *last_tick_s_ < config_.estimation.publish_interval_s) return;
  last_tick_s_ = now_s;
  ++counters_.ticks;
  estimate_and_publish(now_s, out);
  evaluate_alarms(now_s, out);
  schedule_prediction(now_s);
  take_prediction(now_s, out);
}

void Monitor::poll_predictions(double wall_s, std::vector<OutMessage>& out) { take_prediction(clock(wall_s), out); }

void Monitor::take_prediction(double now_s, std::vector<OutMessage>& out) {
  if (auto result = predictor_.take()) apply_prediction(*result, now_s, out);
}

void Monitor::estimate_and_publish(double now_s, std::vector<OutMessage>& out) {
  const model::HoistParameters& hoist = config_.hoist.parameters;
  const int n = config_.hoist.rope_count();
  rotation_state_ = rotation_.state();
  const alarm::OperatingState op = to_alarm_state(rotation_state_, now_s);
  publish("estimate/rotation",
          {{"t", number(rotation_state_.t_s)}, {"valid", rotation_state_.valid && op != alarm::OperatingState::kUnknown},
           {"reason", rotation_state_.reason}, {"source", estimate::to_string(rotation_state_.source)},
           {"speed_m_per_s", number(rotation_state_.speed_m_per_s)},
           {"accel_m_per_s2", number(rotation_state_.accel_m_per_s2)},
           {"rotation_hz", number(rotation_state_.rotation_hz)},
           {"state", alarm::operating_state_name(op)}},
          false, out);

  for (int k = 1; k <= n; ++k)
    sheave_estimates_[static_cast<size_t>(k - 1)] = sheave_harmonics_[static_cast<size_t>(k - 1)].estimate(rotation_);
  drum_estimate_ = drum_harmonics_.estimate(rotation_);
  // Without a usable speed (or position) stream the rotation frequency comes from the
  // deflection spectrum itself (constant speed assumed over the window), and the estimates
  // say so (source "spectrum").
  spectrum_rotation_hz_.reset();
  if (op == alarm::OperatingState::kUnknown) {
    if (auto f = rotation_from_deflection()) {
      spectrum_rotation_hz_ = f;
      for (int k = 1; k <= n; ++k)
        sheave_estimates_[static_cast<size_t>(k - 1)] =
            sheave_harmonics_[static_cast<size_t>(k - 1)].estimate_at_rotation_hz(*f);
      drum_estimate_ = drum_harmonics_.estimate_at_rotation_hz(*f);
    }
  }
  for (int k = 0; k <= n; ++k) {
    const auto& e = k == 0 ? drum_estimate_ : sheave_estimates_[static_cast<size_t>(k - 1)];
    json j = harmonics_json(e);
    j["t"] = number(now_s);
    j["limit_mm"] = number(config_.hoist.groove_deflection_limit_m * 1e3);
    publish(k == 0 ? std::string("estimate/groove/drum") : "estimate/groove/sheave-" + std::to_string(k), j, false, out);
  }

  health_ = ingestor_.health(config_.health, now_s);
  pressures_ok_ = true;
  for (const auto& h : health_)
    if (h.channel.kind == ChannelKind::kEqualizerPressure && !h.valid) pressures_ok_ = false;
  tension_estimate_ = tension_.estimate();
  if (!pressures_ok_) {
    // A faulty pressure sensor must not look like a cylinder that stopped equalising: the
    // end-stop window starts afresh once every cylinder reads healthy again.
    tension_estimate_.valid = false;
    tension_estimate_.reason = "a pressure sensor is faulty (see estimate/health)";
    end_stop_ = estimate::EndStopDetector(static_cast<size_t>(n), config_.estimation.end_stop);
  } else if (tension_estimate_.valid) {
    if (auto p = tension_.latest_pressures_mpa()) end_stop_.push(tension_estimate_.t_s, *p);
  }
  equalisation_ = end_stop_.evaluate();
  if (payload_kg_) {
    load_ = estimate::load_from_payload(hoist, *payload_kg_);
  } else if (tension_estimate_.valid && rotation_state_.valid) {
    estimate::LoadStateEstimate l =
        estimate::load_from_tension(hoist, tension_estimate_.total_tension_n, rotation_state_.state);
    if (l.valid || !load_.valid) load_ = l;  // keep the last decision while it cannot decide
  }
  {
    json ropes = json::array();
    for (size_t i = 0; i < tension_estimate_.tension_n.size(); ++i) {
      ropes.push_back({{"rope", i + 1}, {"tension_n", number(tension_estimate_.tension_n[i])},
                       {"imbalance", number(tension_estimate_.imbalance[i])},
                       {"imbalance_min", number(tension_estimate_.imbalance_min[i])},
                       {"imbalance_max", number(tension_estimate_.imbalance_max[i])}});
    }
    json cylinders = json::array();
    for (size_t i = 0; i < equalisation_.cylinders.size(); ++i) {
      const auto& c = equalisation_.cylinders[i];
      cylinders.push_back({{"cylinder", i + 1}, {"decidable", c.decidable},
                           {"stopped_equalising", c.stopped_equalising},
                           {"elasticity", number(c.elasticity)}, {"correlation", number(c.correlation)}});
    }
    publish("estimate/tension",
            {{"t", number(tension_estimate_.t_s)}, {"valid", tension_estimate_.valid},
             {"reason", tension_estimate_.reason},
             {"mean_tension_n", number(tension_estimate_.mean_tension_n)},
             {"band_covered_s", number(tension_estimate_.band_covered_s)},
             {"ropes", ropes},
             {"load", load_.valid ? json(load_.load == model::Load::kFull ? "full" : "empty") : json()},
             {"load_source", estimate::to_string(load_.source)},
             {"equalizer_valid", equalisation_.valid}, {"equalizer_reason", equalisation_.reason},
             {"cylinders", cylinders}},
            false, out);
  }

  if (tension_estimate_.valid && spectrum_rotation_hz_) {
    const double speed = 2 * std::numbers::pi * hoist.wheel_radius_m * *spectrum_rotation_hz_;  // |c|
    modal_ = estimate::modal_state(hoist, tension_estimate_, speed, *spectrum_rotation_hz_,
                                   estimate::RotationSource::kSpectrum, sheave_estimates_, &drum_estimate_);
  } else if (tension_estimate_.valid && rotation_state_.valid) {
    modal_ = estimate::modal_state(hoist, tension_estimate_, rotation_state_.speed_m_per_s,
                                   rotation_state_.rotation_hz, rotation_state_.source,
                                   sheave_estimates_, &drum_estimate_);
  } else {
    modal_ = {};
    modal_.reason = !tension_estimate_.valid ? "no valid tension: " + tension_estimate_.reason
                                             : "no valid rotation: " + rotation_state_.reason;
  }
  for (const auto& cat : modal_.catenaries) {
    json modes = json::array();
    for (const auto& m : cat.modes) {
      modes.push_back({{"mode", m.pair.mode}, {"f_hz", number(m.pair.natural_hz)},
                       {"harmonic", m.pair.harmonic}, {"excitation_hz", number(m.pair.excitation_hz)},
                       {"margin_pct", number(100 * m.pair.relative_margin)},
                       {"sheave_amplitude_mm", m.sheave_amplitude_mm ? number(*m.sheave_amplitude_mm) : json()},
                       {"drum_amplitude_mm", m.drum_amplitude_mm ? number(*m.drum_amplitude_mm) : json()}});
    }
    publish("estimate/modal/catenary-" + std::to_string(cat.catenary),
            {{"t", number(now_s)}, {"valid", modal_.valid}, {"tension_n", number(cat.tension_n)},
             {"rotation_source", estimate::to_string(modal_.rotation_source)},
             {"speed_m_per_s", number(modal_.speed_m_per_s)}, {"rotation_hz", number(modal_.rotation_hz)},
             {"f_hz", cat.natural_hz}, {"modes", modes}},
            false, out);
  }

  {
    const ingest::IngestCounters c = ingestor_.counters();
    json rejected = json::object();
    for (size_t r = 0; r < ingest::kRejectionCount; ++r)
      if (c.rejected[r]) rejected[ingest::rejection_name(static_cast<ingest::Rejection>(r))] = c.rejected[r];
    json problems = json::array();
    for (const auto& h : health_)
      for (const auto& p : h.problems)
        if (!(optional_input(h.channel.kind) && p.kind == ingest::HealthProblemKind::kNeverReceived))
          problems.push_back({{"channel", h.name}, {"problem", p.message}});
    publish("estimate/health",
            {{"t", number(now_s)}, {"messages", c.messages}, {"accepted_messages", c.accepted_messages},
             {"accepted_samples", c.accepted_samples}, {"rejected", rejected},
             {"seq_gaps", c.seq_gaps}, {"time_gaps", c.time_gaps}, {"problems", problems},
             {"predictions_applied", counters_.predictions_applied},
             {"alarm_transitions", counters_.alarm_transitions}},
            false, out);
  }
}

// The rotation frequency from the spectrum of the groove with the largest deflection, over
// its harmonic window; nullopt when no spectrum shows a rotation.
std::optional<double> Monitor::rotation_from_deflection() {
  const estimate::HarmonicEstimator* best = nullptr;
  double best_amp = 0;
  for (auto& h : sheave_harmonics_) {
    const auto a = h.deflection_amplitude();
    if (a.valid && a.amplitude_mm > best_amp) best_amp = a.amplitude_mm, best = &h;
  }
  if (!best || best->window().samples().size() < 256) return std::nullopt;
  const auto& samples = best->window().samples();
  std::vector<double> e;
  e.reserve(samples.size());
  for (const auto& s : samples) e.push_back(s.value);
  const double dt = (samples.back().t_s - samples.front().t_s) / double(samples.size() - 1);
  std::string error;
  const auto spectrum = spectrum_.amplitude(e, dt, 4, &error);
  if (!spectrum) return std::nullopt;
  const double max_hz = 1.5 * config_.hoist.standard_trip.cruise_speed_m_per_s /
                        (2 * std::numbers::pi * config_.hoist.parameters.wheel_radius_m);
  const estimate::SpectrumRotation rot = estimate::rotation_from_spectrum(*spectrum, {.min_hz = 0.05, .max_hz = max_hz});
  if (!rot.valid) return std::nullopt;
  return rot.rotation_hz;
}

void Monitor::evaluate_alarms(double now_s, std::vector<OutMessage>& out) {
  const int n = config_.hoist.rope_count();
  const alarm::OperatingContext ctx{to_alarm_state(rotation_state_, now_s)};
  emit(engine_.set_context(ctx, now_s), out);

  // Sensors: a channel with any problem. Optional inputs that never came are no fault, nor
  // is a required one during the start-up grace.
  std::vector<bool> channel_ok(ingest::kChannelKindCount * 64, true);
  auto slot = [](ingest::ChannelId id) { return ingest::kind_slot(id.kind) * 64 + size_t(id.index % 64); };
  const bool in_grace = now_s - *start_s_ < config_.estimation.startup_grace_s;
  for (const ingest::ChannelHealth& h : health_) {
    channel_ok[slot(h.channel)] = h.valid;
    std::string detail;
    bool fault = false;
    bool waiting = false;  // a required channel not heard from yet, within the grace
    for (const auto& p : h.problems) {
      if (p.kind == ingest::HealthProblemKind::kNeverReceived && !optional_input(h.channel.kind) && in_grace) {
        waiting = true;
        continue;
      }
      if (p.kind == ingest::HealthProblemKind::kNeverReceived && optional_input(h.channel.kind)) continue;
      fault = true;
      detail += (detail.empty() ? "" : "; ") + p.message;
    }
    // While waiting, the alarm keeps the state it has (restored after a restart, say).
    if (waiting && !fault) continue;
    update_alarm(alarm::sensor_id(h.name), fault ? 1.0 : 0.0, now_s, out, detail);
  }

  // Groove deflection: half the robust peak-to-peak over the window (as the paper measures).
  auto deflection = [&](const estimate::HarmonicEstimate& e, ingest::ChannelId ch, const alarm::AlarmId& id) {
    if (e.deflection.valid && channel_ok[slot(ch)]) update_alarm(id, e.deflection.amplitude_mm, now_s, out);
  };
  for (int k = 1; k <= n; ++k)
    deflection(sheave_estimates_[static_cast<size_t>(k - 1)], {ChannelKind::kSheaveDeflection, k},
               alarm::sheave_deflection_id(k));
  deflection(drum_estimate_, {ChannelKind::kDrumDeflection, 0}, alarm::drum_deflection_id());

  // Tension imbalance |b_k - 1| and equalisation.
  if (tension_estimate_.valid) {
    for (int k = 1; k <= n; ++k) {
      const double b = tension_estimate_.imbalance[static_cast<size_t>(k - 1)];
      update_alarm(alarm::imbalance_id(k), 100 * std::abs(b - 1), now_s, out,
                   "b = " + std::to_string(b).substr(0, 5));
    }
  }
  if (equalisation_.valid && pressures_ok_) {
    for (size_t i = 0; i < equalisation_.cylinders.size(); ++i) {
      const auto& c = equalisation_.cylinders[i];
      if (c.decidable) update_alarm(alarm::equalizer_id(int(i) + 1), c.stopped_equalising ? 1.0 : 0.0, now_s, out);
    }
  }

  // Resonance: the smallest margin of a mode to a harmonic present at its sheave or the drum.
  if (modal_.valid) {
    for (const auto& cat : modal_.catenaries) {
      std::optional<double> margin;
      std::string detail;
      for (const auto& m : cat.modes) {
        const double present = std::max(m.sheave_amplitude_mm.value_or(0), m.drum_amplitude_mm.value_or(0));
        if (present < config_.estimation.resonance_min_excitation_mm) continue;
        const double pct = 100 * std::abs(m.pair.relative_margin);
        if (!margin || pct < *margin) {
          margin = pct;
          char text[160];
          std::snprintf(text, sizeof text, "f%d = %.3f Hz vs harmonic %d at %.3f Hz (%.2f mm)", m.pair.mode,
                        m.pair.natural_hz, m.pair.harmonic, m.pair.excitation_hz, present);
          detail = text;
        }
      }
      if (margin) update_alarm(alarm::resonance_id(cat.catenary), *margin, now_s, out, detail);
    }
  }

  // Amplitude and collision from the latest prediction (and any measured transverse motion).
  if (prediction_ && prediction_->ok) {
    std::vector<double> amp_mm(static_cast<size_t>(n), 0.0);
    for (const auto& c : prediction_->catenaries)
      if (c.catenary >= 1 && c.catenary <= n) amp_mm[static_cast<size_t>(c.catenary - 1)] = c.max_amplitude_m * 1e3;
    for (int k = 1; k <= n; ++k) {
      const size_t i = static_cast<size_t>(k - 1);
      const bool measured = transverse_last_t_s_[i] && now_s - *transverse_last_t_s_[i] < 10;
      const double a = measured ? std::max(amp_mm[i], measured_transverse_mm_[i]) : amp_mm[i];
      update_alarm(alarm::amplitude_id(k), a, now_s, out, measured ? "predicted or measured" : "predicted");
    }
    const double spacing_mm = config_.hoist.clear_spacing_m * 1e3;
    for (int k = 1; k < n; ++k) {
      const double sum = amp_mm[static_cast<size_t>(k - 1)] + amp_mm[static_cast<size_t>(k)];
      char text[160];
      std::snprintf(text, sizeof text, "predicted %.0f + %.0f mm = %.0f mm against %.0f mm clear spacing",
                    amp_mm[static_cast<size_t>(k - 1)], amp_mm[static_cast<size_t>(k)], sum, spacing_mm);
      update_alarm(alarm::collision_id(k), 100 * sum / spacing_mm, now_s, out, text);
    }
  }
  // Predictions stale (inputs there but nothing new) or failed.
  {
    const bool failed = prediction_ && !prediction_->ok;
    // Before the first result, its age counts from the submission: a model run takes
    // seconds, which must not raise the alarm at every start.
    const bool stale = last_submit_s_ && (prediction_ ? now_s - prediction_->t_s : now_s - *last_submit_s_) >
                                             config_.prediction.stale_after_s;
    update_alarm(alarm::model_id(), (failed || stale) ? 1.0 : 0.0, now_s, out,
                 failed ? prediction_->message : stale ? "no prediction for the present state" : "");
  }
  emit(engine_.tick(now_s), out);
}

void Monitor::schedule_prediction(double now_s) {
  if (predictor_.busy() || !tension_estimate_.valid) return;
  const int n = config_.hoist.rope_count();
  for (const auto& e : sheave_estimates_)
    if (!e.valid) return;
  PredictionRequest r;
  r.t_s = now_s;
  r.hoist = config_.hoist.parameters;
  r.trip = config_.hoist.standard_trip;
  const model::Load load = load_.valid ? load_.load : config_.hoist.standard_load;
  r.payload_kg = model::payload_kg(r.hoist, load);
  r.drum = model_harmonics(drum_estimate_, config_.prediction.min_harmonic_mm);
  for (int k = 1; k <= n; ++k) {
    const size_t i = static_cast<size_t>(k - 1);
    r.catenaries.push_back({k, tension_estimate_.imbalance_min[i], tension_estimate_.imbalance_max[i],
                            model_harmonics(sheave_estimates_[i], config_.prediction.min_harmonic_mm)});
  }
  r.settings.mode_count = config_.prediction.mode_count;
  r.settings.time_step_s = config_.prediction.time_step_s;
  r.settings.damping_ratio = config_.prediction.damping_ratio;
  r.band_points = config_.prediction.band_points;

  // Rerun after the interval, or earlier (but not more often than min_interval_s) when the
  // state it depends on has moved.
  bool due = !last_submit_s_ || now_s - *last_submit_s_ >= config_.prediction.interval_s;
  if (!due && last_request_ && now_s - *last_submit_s_ >= config_.prediction.min_interval_s) {
    const PredictionRequest& p = *last_request_;
    bool moved = p.payload_kg != r.payload_kg;
    for (size_t i = 0; i < r.catenaries.size() && !moved; ++i) {
      const auto& a = p.catenaries[i];
      const auto& b = r.catenaries[i];
      moved = std::abs(a.imbalance_min - b.imbalance_min) > config_.prediction.imbalance_change ||
              std::abs(a.imbalance_max - b.imbalance_max) > config_.prediction.imbalance_change;
      auto amp = [](const std::vector<model::Harmonic>& hs, int order) {
        for (const auto& h : hs) if (h.order == order) return h.amplitude_m * 1e3;
        return 0.0;
      };
      for (int m = 1; m <= 5 && !moved; ++m)
        moved = std::abs(amp(a.sheave, m) - amp(b.sheave, m)) > config_.prediction.amplitude_change_mm;
    }
    due = moved;
  }
  if (!due) return;
  r.sequence = next_sequence_++;
  last_request_ = r;
  last_submit_s_ = now_s;
  ++counters_.predictions_submitted;
  predictor_.submit(std::move(r));
}

void Monitor::apply_prediction(const PredictionResult& result, double now_s, std::vector<OutMessage>& out) {
  ++counters_.predictions_applied;
  prediction_ = result;
  const double spacing_mm = config_.hoist.clear_spacing_m * 1e3;
  json cats = json::array();
  for (const auto& c : result.catenaries) {
    json j = {{"t", number(now_s)}, {"state_t", number(result.t_s)}, {"sequence", result.sequence},
              {"ok", c.ok}, {"message", c.message},
              {"max_amplitude_mm", number(c.max_amplitude_m * 1e3)},
              {"imbalance_at_max", number(c.imbalance_at_max)},
              {"time_of_max_s", number(c.time_of_max_s)},
              {"dominant_hz", c.dominant_hz ? number(*c.dominant_hz) : json()},
              {"f1_hz_at_max", number(c.f1_hz_at_max)}, {"runs", c.runs}};
    if (last_request_) {
      for (const auto& in : last_request_->catenaries) {
        if (in.catenary != c.catenary) continue;
        j["imbalance_band"] = {number(in.imbalance_min), number(in.imbalance_max)};
      }
    }
    publish("prediction/catenary-" + std::to_string(c.catenary), j, true, out);
    cats.push_back(j);
  }
  for (size_t i = 0; i + 1 < result.catenaries.size(); ++i) {
    const double sum = (result.catenaries[i].max_amplitude_m + result.catenaries[i + 1].max_amplitude_m) * 1e3;
    publish("prediction/collision/catenary-" + std::to_string(i + 1) + "-" + std::to_string(i + 2),
            {{"t", number(now_s)}, {"sum_mm", number(sum)}, {"clear_spacing_mm", number(spacing_mm)},
             {"share_pct", number(100 * sum / spacing_mm)}},
            true, out);
  }
}

}  // namespace catenary::service
