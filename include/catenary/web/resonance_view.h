// The resonance map of one catenary as the page draws it (the paper's Fig. 9(b)): the exact
// travelling-string frequencies f1 and f2 against the imbalance b over a range around the
// live band, the excitation lines m f_rot of the harmonics present, and the present point.
// Pure computation (model only); SI and Hz.
#pragma once

#include <vector>

#include "catenary/model/hoist.h"

namespace catenary::web {

// The b range a catenary's views cover: the live band [b_min, b_max] widened by 0.1 on each
// side and always holding [0.9, 1.1] (the equalised rope and the +-10 % alarm band), kept
// above the critical b = rho c^2 / P_A (f1 = 0) by 2 %.
struct BRange {
  double lo = 0.9, hi = 1.1;
};
BRange view_range(double b_min, double b_max, double critical_b = 0);

struct ResonanceInput {
  model::HoistParameters hoist;   // rho and L
  double mean_tension_n = 0;      // P_A: the live mean rope tension (estimate/tension)
  double speed_m_per_s = 0;       // c: the live rope speed (estimate/modal)
  double rotation_hz = 0;         // f_rot: the live wheel rotation frequency
  std::vector<int> harmonic_orders;  // m of the harmonics present (sheave k or drum)
  double b_now = 1, b_min = 1, b_max = 1;  // the rope's live b and its band
  int points = 81;                // b samples of the f1, f2 curves
};

struct ExcitationLine {
  int order = 0;        // m
  double hz = 0;        // m f_rot
};

// A b at which f_mode = m f_rot (an intersection the page marks).
struct Crossing {
  int mode = 0;
  int order = 0;
  double b = 0;
  double hz = 0;
};

struct ResonanceView {
  bool valid = false;          // false when P_A or L is not positive
  BRange range;
  std::vector<double> b, f1_hz, f2_hz;
  std::vector<ExcitationLine> excitation;
  std::vector<Crossing> crossings;   // inside the range, ascending b
  double b_now = 1, f1_now_hz = 0, f2_now_hz = 0;
  double b_min = 1, b_max = 1;
};

ResonanceView resonance_view(const ResonanceInput& in);

// The tension at which the exact f_mode equals f_hz at speed c (inverse of
// exact_natural_frequency_hz): with u = sqrt(P/rho), f = n (u^2 - c^2) / (2 L u), so
// u = L f / n + sqrt((L f / n)^2 + c^2) and P = rho u^2. N.
double tension_for_frequency_n(int mode, double f_hz, double speed_m_per_s, double density_kg_per_m,
                               double length_m);

}  // namespace catenary::web
