#include "catenary/service/alarm_evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace catenary::service {

namespace {

using ingest::ChannelKind;

using alarm::AlarmType;
using alarm::OperatingState;

// The alarms on the hazard itself: evaluated from whatever operating state there is.
bool primary(AlarmType type) {
  return type == AlarmType::kCollision || type == AlarmType::kAmplitude || type == AlarmType::kResonance ||
         type == AlarmType::kDeflection || type == AlarmType::kImbalance || type == AlarmType::kEqualizer;
}

// Conditions that persist physically while they cannot be observed: a worn groove stays worn
// while the wheels stand, a rope's natural frequency stays near a harmonic of the cruise
// speed while the winder accelerates. Outside their meaningful states they are held, not
// suppressed.
bool persists_unobserved(AlarmType type) { return type == AlarmType::kDeflection || type == AlarmType::kResonance; }

// The first state (in enum order) of a non-empty set.
OperatingState some_state_of(const alarm::OperatingStateSet& set) {
  for (OperatingState s : {OperatingState::kSteady, OperatingState::kAccelerating, OperatingState::kDecelerating,
                           OperatingState::kStopped, OperatingState::kUnknown})
    if (set.contains(s)) return s;
  return OperatingState::kUnknown;
}

std::string held_reason(AlarmType type, OperatingState state) {
  const std::string why = type == AlarmType::kDeflection
                              ? "a groove's deflection cannot be measured unless the wheels turn"
                              : "a resonance margin is only measured at steady speed";
  return std::string("winder ") + alarm::operating_state_name(state) + ": " + why +
         "; the state of the last observation is held until the next one";
}

}  // namespace

AlarmEvaluator::AlarmEvaluator(const config::MonitorConfig& config, alarm::AlarmEngine& engine)
    : config_(config), engine_(engine) {}

const alarm::AlarmMarks& AlarmEvaluator::marks(const alarm::AlarmId& id) const {
  static const alarm::AlarmMarks kNone;
  const auto it = marks_.find(id);
  return it == marks_.end() ? kNone : it->second;
}

std::vector<alarm::AlarmId> AlarmEvaluator::take_marks_changed() {
  std::vector<alarm::AlarmId> out;
  out.swap(marks_changed_);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

AlarmEvaluator::Policy AlarmEvaluator::decide(const alarm::AlarmId& id, const Estimates& e, double now_s) {
  const alarm::AlarmRule* rule = engine_.rule(id);
  Policy p{alarm::OperatingContext{e.operating_state}, false};
  alarm::AlarmMarks m = marks(id);
  const bool meaningful = rule->meaningful_in.contains(e.operating_state);
  // Without any operating state, a groove spectrum with a rotation in it says the wheels turn:
  // the deflection measured at that rotation is an observation.
  const bool observed_anyway = id.type == AlarmType::kDeflection && e.operating_state == OperatingState::kUnknown &&
                               e.spectrum_rotation_hz.has_value();
  if (!meaningful && (persists_unobserved(id.type) || observed_anyway)) {
    p.ctx.state = some_state_of(rule->meaningful_in);  // the engine keeps the alarm as it is
    p.held = !observed_anyway;
  }
  if (p.held) {
    if (!m.held) m.held_since_s = now_s;
    m.held = true;
    m.held_reason = held_reason(id.type, e.operating_state);
  } else {
    m.held = false;
    m.held_since_s.reset();
    m.held_reason.clear();
  }
  // The why, without the fallback's changing details (estimate/rotation has those): a mark
  // that changed would republish the retained state of every primary alarm.
  m.degraded.clear();
  if (primary(id.type) && e.state_source != StateSource::kSpeed)
    m.degraded = e.state_source == StateSource::kFallback
                     ? std::string("no current speed stream: the operating state comes from the groove spectrum and "
                                   "the cylinder pressures (") +
                           estimate::to_string(e.fallback.confidence) + " confidence)"
                     : "no current speed stream and no fallback state yet: evaluated in operating state unknown";
  auto& slot = marks_[id];
  if (!(slot == m)) {
    slot = std::move(m);
    marks_changed_.push_back(id);
  }
  return p;
}

void AlarmEvaluator::update(const alarm::AlarmId& id, double value, double now_s, const TransitionSink& emit,
                            const std::string& detail) {
  const auto it = policy_.find(id);
  if (it == policy_.end()) return;  // no such alarm
  // A held alarm gets no value: none is an observation of its condition now.
  if (it->second.held) return;
  emit(engine_.update(id, value, now_s, it->second.ctx, detail));
}

void AlarmEvaluator::evaluate_forecast(const wire::ForecastPayload& f, double now_s, const TransitionSink& emit) {
  // Meaningful in every state: the context only keeps the engine's bookkeeping (the latest
  // evaluation's, or unknown before the first; the next evaluation sets the winder's).
  for (const wire::ForecastRopePayload& r : f.ropes) {
    const alarm::AlarmId id = alarm::forecast_id(r.rope);
    if (!engine_.rule(id)) continue;  // no history configured: no forecast rules
    const auto it = policy_.find(id);
    const alarm::OperatingContext ctx =
        it != policy_.end() ? it->second.ctx : alarm::OperatingContext{alarm::OperatingState::kUnknown};
    emit(engine_.update(id, wire::forecast_alarm_value(r), now_s, ctx, wire::forecast_alarm_detail(r)));
  }
}

void AlarmEvaluator::evaluate(const Estimates& e, const PredictionStatus& prediction, double now_s, double start_s,
                              const TransitionSink& emit) {
  const int n = config_.hoist.rope_count();
  // The state of the estimates: the speed stream's, or the fallback's without one; per alarm,
  // the context it is evaluated in (suppressed, held or evaluated), applied to all at once.
  policy_.clear();
  for (const alarm::AlarmState& s : engine_.all_states()) {
    const Policy p = decide(s.id, e, now_s);
    policy_[s.id] = p;
    emit(engine_.update(s.id, std::numeric_limits<double>::quiet_NaN(), now_s, p.ctx));  // time and context only
  }

  // Sensors: a channel with any problem. Optional inputs that never came are no fault, nor
  // is a required one during the start-up grace.
  std::vector<bool> channel_ok(ingest::kChannelKindCount * 64, true);
  auto slot = [](ingest::ChannelId id) { return ingest::kind_slot(id.kind) * 64 + size_t(id.index % 64); };
  const bool in_grace = now_s - start_s < config_.estimation.startup_grace_s;
  for (const ingest::ChannelHealth& h : e.health) {
    channel_ok[slot(h.channel)] = h.valid;
    std::string detail;
    bool fault = false;
    bool waiting = false;  // a required channel not heard from yet, within the grace
    for (const auto& p : h.problems) {
      if (p.kind == ingest::HealthProblemKind::kNeverReceived && !ingest::is_optional_input(h.channel.kind) && in_grace) {
        waiting = true;
        continue;
      }
      if (p.kind == ingest::HealthProblemKind::kNeverReceived && ingest::is_optional_input(h.channel.kind)) continue;
      fault = true;
      detail += (detail.empty() ? "" : "; ") + p.message;
    }
    // While waiting, the alarm keeps the state it has (restored after a restart, say).
    if (waiting && !fault) continue;
    update(alarm::sensor_id(h.name), fault ? 1.0 : 0.0, now_s, emit, detail);
  }

  // Groove deflection: half the robust peak-to-peak over the window (as the paper measures).
  auto deflection = [&](const estimate::HarmonicEstimate& h, ingest::ChannelId ch, const alarm::AlarmId& id) {
    if (h.deflection.valid && channel_ok[slot(ch)]) update(id, h.deflection.amplitude_mm, now_s, emit);
  };
  for (int k = 1; k <= n; ++k)
    deflection(e.sheaves[static_cast<size_t>(k - 1)], {ChannelKind::kSheaveDeflection, k},
               alarm::sheave_deflection_id(k));
  deflection(e.drum, {ChannelKind::kDrumDeflection, 0}, alarm::drum_deflection_id());

  // Tension imbalance |b_k - 1| and equalisation.
  if (e.tension.valid) {
    for (int k = 1; k <= n; ++k) {
      const double b = e.tension.imbalance[static_cast<size_t>(k - 1)];
      update(alarm::imbalance_id(k), 100 * std::abs(b - 1), now_s, emit, "b = " + std::to_string(b).substr(0, 5));
    }
  }
  if (e.equalisation.valid && e.pressures_ok) {
    for (size_t i = 0; i < e.equalisation.cylinders.size(); ++i) {
      const auto& c = e.equalisation.cylinders[i];
      if (c.decidable)
        update(alarm::equalizer_id(int(i) + 1), c.stopped_equalising ? 1.0 : 0.0, now_s, emit);
    }
  }

  // Resonance: the smallest margin of a mode to a harmonic present at its sheave or the drum.
  if (e.modal.valid) {
    for (const auto& cat : e.modal.catenaries) {
      std::optional<double> margin;
      std::string detail;
      for (const auto& m : cat.modes) {
        const double present = std::max(m.sheave_amplitude_mm.value_or(0), m.drum_amplitude_mm.value_or(0));
        if (present < config_.estimation.resonance_min_excitation_mm) continue;
        const double pct = 100 * std::abs(m.pair.relative_margin);
        if (!margin || pct < *margin) {
          margin = pct;
          detail = fmt::format("f{} = {:.3f} Hz vs harmonic {} at {:.3f} Hz ({:.2f} mm)", m.pair.mode,
                               m.pair.natural_hz, m.pair.harmonic, m.pair.excitation_hz, present);
        }
      }
      if (margin) update(alarm::resonance_id(cat.catenary), *margin, now_s, emit, detail);
    }
  }

  // Amplitude and collision from the latest prediction (and any measured transverse motion).
  const PredictionResult* latest = prediction.latest;
  if (latest && latest->ok) {
    std::vector<double> amp_mm(static_cast<size_t>(n), 0.0);
    for (const auto& c : latest->catenaries)
      if (c.catenary >= 1 && c.catenary <= n) amp_mm[static_cast<size_t>(c.catenary - 1)] = c.max_amplitude_m * 1e3;
    // One amplitude per catenary: the larger of the predicted and a current measured one,
    // the same value in its amplitude alarm and in both of its collision sums.
    std::vector<double> now_mm(static_cast<size_t>(n), 0.0);
    std::vector<std::string> source(static_cast<size_t>(n), "predicted");
    for (int k = 1; k <= n; ++k) {
      const size_t i = static_cast<size_t>(k - 1);
      const bool measured = e.transverse_current[i] && e.measured_transverse_mm[i] > amp_mm[i];
      now_mm[i] = measured ? e.measured_transverse_mm[i] : amp_mm[i];
      if (measured) source[i] = "measured";
      const std::string detail =
          e.transverse_current[i]
              ? fmt::format("{} {:.0f} mm (predicted {:.0f} mm, measured {:.0f} mm)", source[i], now_mm[i], amp_mm[i],
                            e.measured_transverse_mm[i])
              : fmt::format("predicted {:.0f} mm (no transverse measurement)", now_mm[i]);
      update(alarm::amplitude_id(k), now_mm[i], now_s, emit, detail);
    }
    const double spacing_mm = config_.hoist.clear_spacing_m * 1e3;
    for (int k = 1; k < n; ++k) {
      const size_t i = static_cast<size_t>(k - 1);
      const double sum = now_mm[i] + now_mm[i + 1];
      update(alarm::collision_id(k), 100 * sum / spacing_mm, now_s, emit,
             fmt::format("{} {:.0f} + {} {:.0f} mm = {:.0f} mm against {:.0f} mm clear spacing", source[i], now_mm[i],
                         source[i + 1], now_mm[i + 1], sum, spacing_mm));
    }
  }
  // Predictions stale (inputs there but nothing new) or failed.
  {
    const bool failed = latest && !latest->ok;
    // Before the first result, its age counts from the submission: a model run takes
    // seconds, which must not raise the alarm at every start.
    const auto& submitted = prediction.last_submit_s;
    const bool stale = submitted && (latest ? now_s - latest->t_s : now_s - *submitted) >
                                        config_.prediction.stale_after_s;
    update(alarm::model_id(), (failed || stale) ? 1.0 : 0.0, now_s, emit,
           failed ? latest->message : stale ? "no prediction for the present state" : "");
  }
  emit(engine_.tick(now_s));
}

}  // namespace catenary::service
