// The speed envelope of a hoist and its advisory (docs/model.md, "Resonance curve and speed
// envelope"): for every cruise speed from a creep speed to the maximum and both load states,
// the worst predicted amplitude of each catenary over its imbalance band and of each
// adjacent pair (the sum of the two, against the clear spacing); from that the cruise-speed
// ranges that keep every pair under the collision warning and every catenary under the
// amplitude warning, and per rope the b range that is safe at a given speed. The excitation
// n c/(2 pi R) moves with the speed, and so do the resonant b of every band. Pure
// computation, SI.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/fast_trip.h"
#include "catenary/model/hoist.h"
#include "catenary/model/resonance_curve.h"

namespace catenary::model {

struct EnvelopeCatenary {
  int catenary = 0;                    // k, 1-based; neighbours in the list are adjacent ropes
  double imbalance_min = 1, imbalance_max = 1;  // its b band
  GrooveExcitation sheave;             // its head sheave's groove harmonics
};

struct EnvelopeRequest {
  HoistParameters hoist;
  double clear_spacing_m = 0;          // between adjacent catenaries at rest
  // The trip's shape; its cruise speed runs over the grid below.
  double distance_m = 0;
  double acceleration_m_per_s2 = 0, deceleration_m_per_s2 = 0;
  TripDirection direction = TripDirection::kDescending;
  double creep_speed_m_per_s = 0.5;
  double max_speed_m_per_s = 0;        // included even when off the grid
  double speed_step_m_per_s = 0.1;
  GrooveExcitation drum;
  std::vector<EnvelopeCatenary> catenaries;
  // The limits: a pair's sum against collision_warning_fraction of the clear spacing, each
  // catenary against amplitude_warning_m.
  double collision_warning_fraction = 0.6;   // the daemon's collision warning, 60 %
  double amplitude_warning_m = 0.04;         // its amplitude warning, 40 mm
  int band_points = 7;                 // b across each band, plus its resonant ones
  // The advisory: each rope's safe b at this speed (0: the highest safe cruise speed, or the
  // maximum when none is safe), over the grid below, both loads.
  double advisory_speed_m_per_s = 0;
  double advisory_b_from = 0.7, advisory_b_to = 1.3, advisory_b_step = 0.01;
  FastTripSettings settings;
  TripEvaluation evaluation = TripEvaluation::kFast;

  std::string validate() const;        // empty when valid
};

// One cruise speed and load.
struct EnvelopeRow {
  double speed_m_per_s = 0;
  Load load = Load::kEmpty;
  std::vector<double> catenary_max_m;  // per catenary, worst over its band (+inf: critical speed)
  std::vector<double> worst_imbalance; // the b that gave it
  std::vector<double> pair_sum_m;      // per adjacent pair (k, k+1)
  bool within_limits = false;          // every pair and every catenary under its warning
};

struct SpeedRange {
  double from_m_per_s = 0, to_m_per_s = 0;
};

struct SafeImbalance {
  int catenary = 0;
  std::vector<std::pair<double, double>> ranges;  // b intervals (grid points) safe at the advisory speed
};

struct SpeedEnvelope {
  bool ok = false;
  std::string message;
  std::vector<double> speeds_m_per_s;
  std::vector<EnvelopeRow> rows;       // per speed, empty then full
  std::vector<SpeedRange> safe_speeds; // runs of grid speeds within limits for both loads
  double advisory_speed_m_per_s = 0;
  std::vector<SafeImbalance> safe_imbalance;
  long trips = 0;                      // trips computed
};

SpeedEnvelope speed_envelope(const EnvelopeRequest& request);

}  // namespace catenary::model
