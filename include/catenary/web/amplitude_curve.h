// The predicted amplitude against b of one catenary (the paper's Figs. 9(a) and 10): per b,
// the maximum midspan amplitude over the standard trip and the exact f1 at cruise. Pure
// computation (model only): amplitude_curve() is model::resonance_curve (the fast trip per
// b, model/resonance_curve.h), the curve catenary-sim curve and the history use too.
#pragma once

#include <string>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/hoist.h"
#include "catenary/model/simulation.h"

namespace catenary::web {

struct AmplitudeCurveInput {
  model::HoistParameters hoist;
  model::TripProfile trip;                 // the standard trip (hoist file)
  double payload_kg = 0;                   // m_m of the live (or standard) load
  std::vector<model::Harmonic> sheave;     // head sheave k's groove harmonics (SI)
  std::vector<model::Harmonic> drum;       // the drum's (SI)
  model::SimulationSettings settings;      // N, damping, x/L (the daemon's prediction settings;
                                           // dt only where the fast trip falls back to Newmark)
  std::vector<double> b;                   // where to evaluate, ascending
};

struct AmplitudePoint {
  double b = 1;
  bool ok = false;
  std::string message;                     // why not ok
  double max_amplitude_mm = 0;             // max |y(L/2, t)| over the trip
  double f1_hz = 0;                        // exact f1 at cruise: P = b P_A(cruise, mid-trip)
};

struct AmplitudeCurve {
  bool ok = false;                         // every point ok
  std::string message;
  std::vector<AmplitudePoint> points;
  int runs = 0;                            // trips computed
};

AmplitudeCurve amplitude_curve(const AmplitudeCurveInput& in);

// `points` b values evenly over [lo, hi], plus every b inside where the exact f1 or f2 at
// cruise meets m f_rot for a harmonic order present (the undamped response peaks sharply
// there, so an even grid alone could step over the top), ascending.
std::vector<double> curve_b_values(const AmplitudeCurveInput& in, double lo, double hi, int points);

}  // namespace catenary::web
