// One catenary over one trip: tension, kinematics and groove excitation driving the
// Galerkin + Newmark model. Pure computation; the outcome is data, not exceptions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/hoist.h"
#include "catenary/model/newmark.h"
#include "catenary/model/speed_profile.h"

namespace catenary::model {

struct CatenaryCase {
  HoistParameters hoist;
  TripProfile trip;              // direction and distance fix where the hanging length starts
  SpeedProfile speed = SpeedProfile::constant(0.0, 1.0);
  double imbalance = 1.0;        // b_k: P_k = b_k P_A (paper Eq. 2)
  double payload_kg = 0;         // m_m of this trip
  GrooveExcitation drum;         // e1, at x = 0
  GrooveExcitation sheave;       // e2, at x = L
};

struct SimulationSettings {
  int mode_count = 16;                 // N (the paper's)
  double time_step_s = 1e-3;
  double damping_ratio = 0;            // modal zeta; 0 reproduces the paper
  double output_position = 0.5;        // x / L where y is reported (midspan by default)
  bool record_series = true;           // keep t, c, P, e1, e2 and y for every step
  // |dc/dt| below which the speed counts as constant for the dominant frequency.
  double steady_accel_tolerance_m_per_s2 = 1e-9;

  // Empty when valid, else what is wrong.
  std::string validate() const;
};

struct SimulationSeries {
  std::vector<double> t_s, speed_m_per_s, tension_n, e1_m, e2_m, y_m;
};

struct SimulationResult {
  bool ok = false;
  std::string message;                      // why not ok
  double max_abs_displacement_m = 0;        // max |y(x_out, t)| over the trip
  double time_of_max_s = 0;
  std::optional<double> dominant_frequency_hz;  // of y over the constant-speed part
  std::optional<TimeInterval> steady_interval;
  double min_tension_n = 0, max_tension_n = 0;
  SimulationSeries series;                  // filled when record_series
  NewmarkStats solver;
};

SimulationResult simulate_trip(const CatenaryCase& c, const SimulationSettings& settings);

}  // namespace catenary::model
