#include "catenary/service/prediction_scheduler.h"

#include <cmath>

#include "catenary/model/tension.h"

namespace catenary::service {

namespace {

// Groove harmonics for the model (SI), leaving out the negligible ones.
std::vector<model::Harmonic> model_harmonics(const estimate::HarmonicEstimate& e, double min_mm) {
  std::vector<model::Harmonic> out;
  if (!e.valid) return out;
  for (const auto& h : e.harmonics)
    if (h.amplitude_mm >= min_mm) out.push_back({h.order, h.amplitude_mm * 1e-3, h.phase_rad});
  return out;
}

double amplitude_mm(const std::vector<model::Harmonic>& hs, int order) {
  for (const auto& h : hs)
    if (h.order == order) return h.amplitude_m * 1e3;
  return 0.0;
}

}  // namespace

PredictionScheduler::PredictionScheduler(const config::MonitorConfig& config, Predictor& predictor)
    : config_(config), predictor_(predictor) {}

PredictionRequest PredictionScheduler::request_for(const Estimates& e, double now_s) const {
  PredictionRequest r;
  r.t_s = now_s;
  r.hoist = config_.hoist.parameters;
  r.trip = config_.hoist.standard_trip;
  const model::Load load = e.load.valid ? e.load.load : config_.hoist.standard_load;
  r.payload_kg = model::payload_kg(r.hoist, load);
  r.drum = model_harmonics(e.drum, config_.prediction.min_harmonic_mm);
  const int n = config_.hoist.rope_count();
  for (int k = 1; k <= n; ++k) {
    const size_t i = static_cast<size_t>(k - 1);
    r.catenaries.push_back({k, e.tension.imbalance_min[i], e.tension.imbalance_max[i],
                            model_harmonics(e.sheaves[i], config_.prediction.min_harmonic_mm)});
  }
  r.settings.mode_count = config_.prediction.mode_count;
  r.settings.time_step_s = config_.prediction.time_step_s;
  r.settings.damping_ratio = config_.prediction.damping_ratio;
  r.band_points = config_.prediction.band_points;
  return r;
}

bool PredictionScheduler::moved_since_last(const PredictionRequest& r) const {
  const PredictionRequest& p = *last_request_;
  if (p.payload_kg != r.payload_kg) return true;
  for (size_t i = 0; i < r.catenaries.size(); ++i) {
    const auto& a = p.catenaries[i];
    const auto& b = r.catenaries[i];
    if (std::abs(a.imbalance_min - b.imbalance_min) > config_.prediction.imbalance_change ||
        std::abs(a.imbalance_max - b.imbalance_max) > config_.prediction.imbalance_change)
      return true;
    for (int m = 1; m <= 5; ++m)
      if (std::abs(amplitude_mm(a.sheave, m) - amplitude_mm(b.sheave, m)) > config_.prediction.amplitude_change_mm)
        return true;
  }
  return false;
}

bool PredictionScheduler::schedule(const Estimates& e, double now_s) {
  if (predictor_.busy() || !e.tension.valid) return false;
  for (const auto& s : e.sheaves)
    if (!s.valid) return false;
  PredictionRequest r = request_for(e, now_s);
  // Rerun after the interval, or earlier (but not more often than min_interval_s) when the
  // state it depends on has moved.
  bool due = !last_submit_s_ || now_s - *last_submit_s_ >= config_.prediction.interval_s;
  if (!due && last_request_ && now_s - *last_submit_s_ >= config_.prediction.min_interval_s)
    due = moved_since_last(r);
  if (!due) return false;
  r.sequence = next_sequence_++;
  last_request_ = r;
  last_submit_s_ = now_s;
  predictor_.submit(std::move(r));
  return true;
}

std::optional<PredictionResult> PredictionScheduler::take() {
  auto result = predictor_.take();
  if (result) latest_ = *result;
  return result;
}

}  // namespace catenary::service
