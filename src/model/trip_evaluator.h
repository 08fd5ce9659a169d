// One trip for any b of a band, by the fast trip or by Newmark (private to the model
// library): what a resonance curve and a speed envelope call for every point.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "catenary/model/fast_trip.h"
#include "catenary/model/resonance_curve.h"
#include "catenary/model/simulation.h"

namespace catenary::model {

class TripEvaluator {
 public:
  struct Outcome {
    bool ok = false;
    std::string message;
    double max_m = 0, time_s = 0;
    TripPhase phase = TripPhase::kCruise;
  };

  static std::optional<TripEvaluator> make(const HoistParameters& h, const TripProfile& trip, double payload,
                                           const GrooveExcitation& drum, const GrooveExcitation& sheave,
                                           const FastTripSettings& st, TripEvaluation how, double b_lo, double b_hi,
                                           std::shared_ptr<const ModeTable> table, std::string* error,
                                           PlanFailure* failure) {
    TripEvaluator e;
    if (how == TripEvaluation::kFast) {
      e.plan_ = TripPlan::make(h, trip, payload, drum, sheave, st, b_lo, b_hi, error, std::move(table), failure);
      if (!e.plan_) return std::nullopt;
      return e;
    }
    // The reference: the critical speed is checked as the fast trip does.
    if (!gyroscopic_range(h, trip, payload, b_lo, b_hi, error)) {
      if (failure) *failure = PlanFailure::kCriticalSpeed;
      return std::nullopt;
    }
    e.case_.hoist = h;
    e.case_.trip = trip;
    e.case_.speed = SpeedProfile::trapezoidal(trip);
    e.case_.payload_kg = payload;
    e.case_.drum = drum;
    e.case_.sheave = sheave;
    e.settings_.mode_count = st.mode_count;
    e.settings_.time_step_s = st.newmark_time_step_s;
    e.settings_.damping_ratio = st.damping_ratio;
    e.settings_.output_position = st.output_position;
    e.settings_.record_series = false;
    if (failure) *failure = PlanFailure::kNone;
    return e;
  }

  // floor_m as TripPlan::run: max_m is exact when >= floor_m (Newmark: always exact).
  Outcome run(double b, double floor_m = 0) const {
    Outcome o;
    if (plan_) {
      const FastTripResult r = plan_->run(b, false, floor_m);
      o.ok = r.ok;
      o.message = r.message;
      o.max_m = r.max_abs_displacement_m;
      o.time_s = r.time_of_max_s;
      o.phase = r.phase_of_max;
      return o;
    }
    CatenaryCase c = case_;
    c.imbalance = b;
    const SimulationResult r = simulate_trip(c, settings_);
    o.ok = r.ok;
    o.message = r.message;
    o.max_m = r.max_abs_displacement_m;
    o.time_s = r.time_of_max_s;
    return o;
  }

 private:
  TripEvaluator() = default;
  std::optional<TripPlan> plan_;
  CatenaryCase case_;
  SimulationSettings settings_;
};

}  // namespace catenary::model
