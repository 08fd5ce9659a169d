#include "catenary/service/alarm_evaluator.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace catenary::service {

namespace {

using ingest::ChannelKind;

// Inputs that a hoist may not have: their absence is not a sensor fault.
bool optional_input(ChannelKind kind) {
  return kind == ChannelKind::kWinderPosition || kind == ChannelKind::kWinderPayload ||
         kind == ChannelKind::kCatenaryTransverse;
}

}  // namespace

AlarmEvaluator::AlarmEvaluator(const config::MonitorConfig& config, alarm::AlarmEngine& engine)
    : config_(config), engine_(engine) {}

void AlarmEvaluator::update(const alarm::AlarmId& id, double value, double now_s, alarm::OperatingContext ctx,
                            const TransitionSink& emit, const std::string& detail) {
  if (!engine_.has(id)) return;
  emit(engine_.update(id, value, now_s, ctx, detail));
}

void AlarmEvaluator::evaluate_forecast(const wire::ForecastPayload& f, double now_s, const TransitionSink& emit) {
  // Meaningful in every state: the context only keeps the engine's bookkeeping (unknown here,
  // the next evaluation sets the winder's).
  const alarm::OperatingContext ctx{alarm::OperatingState::kUnknown};
  for (const wire::ForecastRopePayload& r : f.ropes)
    update(alarm::forecast_id(r.rope), wire::forecast_alarm_value(r), now_s, ctx, emit, wire::forecast_alarm_detail(r));
}

void AlarmEvaluator::evaluate(const Estimates& e, const PredictionStatus& prediction, double now_s, double start_s,
                              const TransitionSink& emit) {
  const int n = config_.hoist.rope_count();
  // The state of the estimates: the speed stream's, or the fallback's without one.
  const alarm::OperatingContext ctx{e.operating_state};
  emit(engine_.set_context(ctx, now_s));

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
    update(alarm::sensor_id(h.name), fault ? 1.0 : 0.0, now_s, ctx, emit, detail);
  }

  // Groove deflection: half the robust peak-to-peak over the window (as the paper measures).
  auto deflection = [&](const estimate::HarmonicEstimate& h, ingest::ChannelId ch, const alarm::AlarmId& id) {
    if (h.deflection.valid && channel_ok[slot(ch)]) update(id, h.deflection.amplitude_mm, now_s, ctx, emit);
  };
  for (int k = 1; k <= n; ++k)
    deflection(e.sheaves[static_cast<size_t>(k - 1)], {ChannelKind::kSheaveDeflection, k},
               alarm::sheave_deflection_id(k));
  deflection(e.drum, {ChannelKind::kDrumDeflection, 0}, alarm::drum_deflection_id());

  // Tension imbalance |b_k - 1| and equalisation.
  if (e.tension.valid) {
    for (int k = 1; k <= n; ++k) {
      const double b = e.tension.imbalance[static_cast<size_t>(k - 1)];
      update(alarm::imbalance_id(k), 100 * std::abs(b - 1), now_s, ctx, emit, "b = " + std::to_string(b).substr(0, 5));
    }
  }
  if (e.equalisation.valid && e.pressures_ok) {
    for (size_t i = 0; i < e.equalisation.cylinders.size(); ++i) {
      const auto& c = e.equalisation.cylinders[i];
      if (c.decidable)
        update(alarm::equalizer_id(int(i) + 1), c.stopped_equalising ? 1.0 : 0.0, now_s, ctx, emit);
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
      if (margin) update(alarm::resonance_id(cat.catenary), *margin, now_s, ctx, emit, detail);
    }
  }

  // Amplitude and collision from the latest prediction (and any measured transverse motion).
  const PredictionResult* latest = prediction.latest;
  if (latest && latest->ok) {
    std::vector<double> amp_mm(static_cast<size_t>(n), 0.0);
    for (const auto& c : latest->catenaries)
      if (c.catenary >= 1 && c.catenary <= n) amp_mm[static_cast<size_t>(c.catenary - 1)] = c.max_amplitude_m * 1e3;
    for (int k = 1; k <= n; ++k) {
      const size_t i = static_cast<size_t>(k - 1);
      const bool measured = e.transverse_current[i];
      const double a = measured ? std::max(amp_mm[i], e.measured_transverse_mm[i]) : amp_mm[i];
      update(alarm::amplitude_id(k), a, now_s, ctx, emit, measured ? "predicted or measured" : "predicted");
    }
    const double spacing_mm = config_.hoist.clear_spacing_m * 1e3;
    for (int k = 1; k < n; ++k) {
      const double sum = amp_mm[static_cast<size_t>(k - 1)] + amp_mm[static_cast<size_t>(k)];
      update(alarm::collision_id(k), 100 * sum / spacing_mm, now_s, ctx, emit,
             fmt::format("predicted {:.0f} + {:.0f} mm = {:.0f} mm against {:.0f} mm clear spacing",
                         amp_mm[static_cast<size_t>(k - 1)], amp_mm[static_cast<size_t>(k)], sum, spacing_mm));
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
    update(alarm::model_id(), (failed || stale) ? 1.0 : 0.0, now_s, ctx, emit,
           failed ? latest->message : stale ? "no prediction for the present state" : "");
  }
  emit(engine_.tick(now_s));
}

}  // namespace catenary::service
