// The resonance curve of one catenary (docs/model.md, "Resonance curve and speed envelope"):
// for each b of a grid, the largest predicted midspan amplitude over a trip and the exact
// f1 at cruise, for one trip profile and load. Pure computation, SI.
#pragma once

#include <string>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/fast_trip.h"
#include "catenary/model/hoist.h"

namespace catenary::model {

// How each trip of a curve or an envelope is computed.
enum class TripEvaluation {
  kFast,     // fast_trip.h (the default)
  kNewmark,  // simulate_trip, N modes at newmark_time_step_s: the reference, ~9 ms a trip
};

// b_i = from + i step for i = 0, 1, ... up to `to`, which is included when it lies on the
// grid (within 1e-6 of a step); computed, not accumulated. Empty when step <= 0 or to < from.
std::vector<double> imbalance_grid(double from, double to, double step);

struct CurveRequest {
  HoistParameters hoist;
  TripProfile trip;
  double payload_kg = 0;
  GrooveExcitation drum, sheave;       // e1 at the drum, e2 at the sheave
  std::vector<double> imbalances;      // the grid of b (ascending)
  FastTripSettings settings;
  TripEvaluation evaluation = TripEvaluation::kFast;
};

struct CurvePoint {
  double imbalance = 1;
  double max_amplitude_m = 0;          // max |y(x_out, t)| over the trip
  double f1_hz = 0;                    // exact, at cruise halfway along the trip
  double time_of_max_s = 0;
  TripPhase phase_of_max = TripPhase::kCruise;
};

struct ResonanceCurve {
  bool ok = false;
  std::string message;                 // why not ok
  std::vector<CurvePoint> points;
};

ResonanceCurve resonance_curve(const CurveRequest& request);

}  // namespace catenary::model
