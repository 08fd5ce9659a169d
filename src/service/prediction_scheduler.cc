#include "catenary/service/prediction_scheduler.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "catenary/model/speed_profile.h"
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

// Two profiles the model cannot tell apart at the sensors' resolution: the same direction and
// load, cruise speeds within 0.05 m/s (the excitation m c / (2 pi R) moves by under 0.5 %
// at full speed), ramps within 0.05 m/s^2 and distances within 1 %.
bool same_profile(const PredictionTrip& a, const PredictionTrip& b) {
  const model::TripProfile &p = a.trip, &q = b.trip;
  return p.direction == q.direction && a.payload_kg == b.payload_kg &&
         std::abs(p.cruise_speed_m_per_s - q.cruise_speed_m_per_s) <= 0.05 &&
         std::abs(p.acceleration_m_per_s2 - q.acceleration_m_per_s2) <= 0.05 &&
         std::abs(p.deceleration_m_per_s2 - q.deceleration_m_per_s2) <= 0.05 &&
         std::abs(p.distance_m - q.distance_m) <= 0.01 * std::max(p.distance_m, q.distance_m);
}

const char* load_text(const std::optional<model::Load>& load) {
  if (!load) return "load unknown";
  return *load == model::Load::kFull ? "full" : "empty";
}

// e.g. "observed 6.00 m/s down 670 m empty".
std::string observed_name(const model::TripProfile& p, const std::optional<model::Load>& load) {
  char text[96];
  std::snprintf(text, sizeof text, "observed %.2f m/s %s %.0f m %s", p.cruise_speed_m_per_s,
                p.direction == model::TripDirection::kDescending ? "down" : "up", p.distance_m, load_text(load));
  return text;
}

// The lowest configured threshold of the first rule of a type (its warning, normally).
std::optional<double> first_threshold(const std::vector<alarm::AlarmRule>& rules, alarm::AlarmType type) {
  for (const auto& r : rules)
    if (r.id.type == type) return r.threshold(r.lowest_severity());
  return std::nullopt;
}

}  // namespace

PredictionScheduler::PredictionScheduler(const config::MonitorConfig& config, Predictor& predictor)
    : config_(&config), predictor_(&predictor) {}

void PredictionScheduler::take_state(PredictionScheduler&& old) {
  const config::MonitorConfig* config = config_;
  Predictor* predictor = predictor_;
  *this = std::move(old);
  config_ = config;
  predictor_ = predictor;
}

void PredictionScheduler::observe(const Estimates& e) {
  live_load_ = e.load.valid ? std::optional(e.load.load) : std::nullopt;
  // The speed stream counts as missing once it has been for kSpeedMissingHoldS: a dropout of
  // a few blocks (a broker or network hiccup) must not swing the prediction to the standard
  // trip and back, raising and clearing amplitude alarms of a trip nobody runs.
  if (e.state_source == StateSource::kSpeed) speed_missing_since_s_.reset();
  else if (!speed_missing_since_s_) speed_missing_since_s_ = e.t_s;
  speed_from_fallback_ = speed_missing_since_s_ && e.t_s - *speed_missing_since_s_ >= kSpeedMissingHoldS;
  for (const estimate::Trip& trip : e.completed_trips) {
    const estimate::TripProfileConversion c = estimate::to_trip_profile(trip, config_->hoist.standard_trip);
    if (!c.profile) continue;  // no distance or speed: nothing the model could run
    PredictionTrip t;
    t.trip = *c.profile;
    t.source = TripProfileSource::kObserved;
    // The load at the refresh that saw the trip end (the load estimator follows the weighing).
    if (e.load.valid) t.load = e.load.load;
    t.payload_kg = model::payload_kg(config_->hoist.parameters, t.load.value_or(config_->hoist.standard_load));
    t.name = observed_name(t.trip, t.load);
    observed_.push_front(std::move(t));
    while (observed_.size() > static_cast<size_t>(config_->prediction.trip_profiles)) observed_.pop_back();
  }
  // A dropout of the speed stream during a trip (the phase unknown, the same trip still open
  // in the trip detector, which bridges gaps up to its max_bridge_s): what the trip had given
  // stands, its profile or the wait for its top speed. Dropping it would put the standard trip
  // in its place for the first trip of all, the swing kSpeedMissingHoldS is there to prevent.
  // After that hold the standard trip joins the profile (trips()), and a wait ends: the
  // standard trip is predicted rather than nothing.
  const bool dropout = e.trip_phase == estimate::TripPhase::kUnknown && e.trip_in_progress &&
                       open_trip_start_t_s_ == e.trip_in_progress->start_t_s;
  if (dropout) {
    if (speed_from_fallback_) waiting_for_cruise_ = false;
    return;
  }
  // The trip in progress once it has reached its top speed (cruising, slowing down, or at
  // rest for less than the trip detector's stop_hold_s, after which it ends as a completed
  // trip): at that speed, with the standard trip's distance and ramps, so that a faster trip
  // than any seen raises its alarms before it ends, and the first trip is not judged by the
  // standard one, not even in the second between its stop and its end.
  current_.reset();
  waiting_for_cruise_ = false;
  open_trip_start_t_s_.reset();
  if (e.trip_in_progress && e.trip_phase != estimate::TripPhase::kUnknown)
    open_trip_start_t_s_ = e.trip_in_progress->start_t_s;
  const bool at_top = e.trip_phase == estimate::TripPhase::kCruising ||
                      e.trip_phase == estimate::TripPhase::kDecelerating || e.trip_phase == estimate::TripPhase::kStopped;
  if (e.trip_in_progress && at_top && e.trip_in_progress->peak_speed_m_per_s > 0) {
    PredictionTrip t;
    t.trip = config_->hoist.standard_trip;
    t.trip.cruise_speed_m_per_s = e.trip_in_progress->peak_speed_m_per_s;
    if (e.trip_in_progress->direction) t.trip.direction = *e.trip_in_progress->direction;
    t.source = TripProfileSource::kCurrent;
    t.load = live_load_;
    t.payload_kg = model::payload_kg(config_->hoist.parameters, t.load.value_or(config_->hoist.standard_load));
    t.name = "current " + observed_name(t.trip, t.load).substr(std::string("observed ").size());
    current_ = std::move(t);
  } else if (e.trip_in_progress && e.trip_phase == estimate::TripPhase::kAccelerating) {
    waiting_for_cruise_ = true;
  }
}

std::vector<PredictionTrip> PredictionScheduler::trips() const {
  std::vector<PredictionTrip> out;
  if (current_) out.push_back(*current_);
  for (const PredictionTrip& t : observed_)
    if (std::none_of(out.begin(), out.end(), [&](const PredictionTrip& o) { return same_profile(o, t); }))
      out.push_back(t);
  // The standard trip when no trip has been seen, and also while the speed stream is missing:
  // the trips seen then have the groove spectrum's speed, a few per cent uncertain, and near a
  // resonance a few per cent of excitation frequency change the amplitude several-fold. The
  // worse of the two decides: a missing helper stream never hides a hazard (docs/service.md).
  if (out.empty() || speed_from_fallback_) {
    PredictionTrip t;
    t.trip = config_->hoist.standard_trip;
    t.load = live_load_.value_or(config_->hoist.standard_load);
    t.payload_kg = model::payload_kg(config_->hoist.parameters, *t.load);
    t.name = "standard";
    if (std::none_of(out.begin(), out.end(), [&](const PredictionTrip& o) { return same_profile(o, t); }))
      out.push_back(std::move(t));
  }
  return out;
}

AdvisoryRequest PredictionScheduler::advisory_for() const {
  AdvisoryRequest a;
  const model::TripProfile& standard = config_->hoist.standard_trip;
  // The shape (distance, ramps, direction) and the present speed of the newest trip seen.
  a.shape = observed_.empty() ? standard : observed_.front().trip;
  a.present_speed_m_per_s = current_ ? current_->trip.cruise_speed_m_per_s : a.shape.cruise_speed_m_per_s;
  a.creep_speed_m_per_s = config_->prediction.advisory_creep_speed_m_per_s;
  a.max_speed_m_per_s = config_->prediction.advisory_max_speed_m_per_s;
  if (a.max_speed_m_per_s <= 0) {
    a.max_speed_m_per_s = standard.cruise_speed_m_per_s;
    for (const PredictionTrip& t : trips()) a.max_speed_m_per_s = std::max(a.max_speed_m_per_s, t.trip.cruise_speed_m_per_s);
  }
  a.max_speed_m_per_s = std::max(a.max_speed_m_per_s, a.creep_speed_m_per_s);
  a.clear_spacing_m = config_->hoist.clear_spacing_m;
  // The limits are the alarms' own warnings (collision in % of the spacing, amplitude in mm).
  if (auto pct = first_threshold(config_->rules, alarm::AlarmType::kCollision)) a.collision_warning_fraction = *pct / 100;
  if (auto mm = first_threshold(config_->rules, alarm::AlarmType::kAmplitude)) a.amplitude_warning_m = *mm * 1e-3;
  return a;
}

PredictionRequest PredictionScheduler::request_for(const Estimates& e, double now_s) const {
  PredictionRequest r;
  r.t_s = now_s;
  r.hoist = config_->hoist.parameters;
  r.trips = trips();
  r.trip = r.trips.front().trip;
  r.payload_kg = r.trips.front().payload_kg;
  r.drum = model_harmonics(e.drum, config_->prediction.min_harmonic_mm);
  const int n = config_->hoist.rope_count();
  for (int k = 1; k <= n; ++k) {
    const size_t i = static_cast<size_t>(k - 1);
    r.catenaries.push_back({k, e.tension.imbalance_min[i], e.tension.imbalance_max[i],
                            model_harmonics(e.sheaves[i], config_->prediction.min_harmonic_mm)});
  }
  r.settings.mode_count = config_->prediction.mode_count;
  r.settings.time_step_s = config_->prediction.time_step_s;
  r.settings.damping_ratio = config_->prediction.damping_ratio;
  r.band_points = config_->prediction.band_points;
  return r;
}

bool PredictionScheduler::moved_since_last(const PredictionRequest& r) const {
  const PredictionRequest& p = *last_request_;
  if (p.payload_kg != r.payload_kg) return true;
  // Another set of trips run (the driver slowed down, the load changed): rerun now.
  if (p.trips.size() != r.trips.size()) return true;
  for (size_t i = 0; i < r.trips.size(); ++i)
    if (!same_profile(p.trips[i], r.trips[i])) return true;
  for (size_t i = 0; i < r.catenaries.size(); ++i) {
    const auto& a = p.catenaries[i];
    const auto& b = r.catenaries[i];
    if (std::abs(a.imbalance_min - b.imbalance_min) > config_->prediction.imbalance_change ||
        std::abs(a.imbalance_max - b.imbalance_max) > config_->prediction.imbalance_change)
      return true;
    for (int m = 1; m <= 5; ++m)
      if (std::abs(amplitude_mm(a.sheave, m) - amplitude_mm(b.sheave, m)) > config_->prediction.amplitude_change_mm)
        return true;
  }
  return false;
}

bool PredictionScheduler::schedule(const Estimates& e, double now_s) {
  observe(e);  // every refresh's trips, even when no request goes out now
  // Busy with no run of ours: a run of the scheduler this one replaced (a reload), watched
  // from now on.
  if (predictor_->busy()) watch_.seen_busy(now_s);
  if (predictor_->busy() || !e.tension.valid) return false;
  // The first trip seen accelerates: its top speed, not the standard trip's, decides.
  if (waiting_for_cruise_ && observed_.empty()) return false;
  for (const auto& s : e.sheaves)
    if (!s.valid) return false;
  PredictionRequest r = request_for(e, now_s);
  // Rerun after the interval, or earlier (but not more often than min_interval_s) when the
  // state it depends on has moved.
  bool due = !last_submit_s_ || now_s - *last_submit_s_ >= config_->prediction.interval_s;
  if (!due && last_request_ && now_s - *last_submit_s_ >= config_->prediction.min_interval_s)
    due = moved_since_last(r);
  if (!due) return false;
  const double every_s = config_->prediction.advisory_interval_s;
  if (every_s > 0 && (!last_advisory_s_ || now_s - *last_advisory_s_ >= every_s)) {
    r.advisory = advisory_for();
    last_advisory_s_ = now_s;
  }
  r.sequence = next_sequence_++;
  last_request_ = r;
  last_submit_s_ = now_s;
  if (!first_submit_s_) first_submit_s_ = now_s;
  watch_.started(now_s);
  predictor_->submit(std::move(r));
  return true;
}

std::optional<PredictionResult> PredictionScheduler::take(double now_s) {
  auto result = predictor_->take();
  if (!result) return result;
  // Ours when asked for at or after our first request: the requests of the scheduler this
  // one replaced all went out before it existed.
  const bool ours = first_submit_s_ && result->t_s >= *first_submit_s_;
  if (!ours) {
    if (!predictor_->busy()) watch_.finished(now_s);  // else our own run goes on, watched
    return std::nullopt;
  }
  watch_.finished(now_s);
  latest_ = *result;
  return result;
}

}  // namespace catenary::service
