// Equilibrator pressures along the paper's trip: p_k = b_k P_A(t) / A, with P_A of paper
// Eq. (3) following the conveyance's acceleration and hanging length (the common movement).
#pragma once

#include <functional>
#include <random>
#include <vector>

#include "../model/paper.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "synthetic.h"

namespace catenary::testing {

inline constexpr double kPaperAreaM2 = 0.0201;  // interface.md: 160 mm bore, no offset

// P_A(t) on the monitored (descending) side, N: a_up = -dc/dt since c > 0 downward.
inline double paper_mean_tension_n(const model::SpeedProfile& p, double t, double payload_kg) {
  const auto h = paper_hoist();
  const auto k = p.at(t);
  return model::mean_rope_tension_n(h, payload_kg, h.hanging_length_at_top_m + k.position_m,
                                    -k.accel_m_per_s2);
}

// Snapshots at rate_hz over [0, t_end_s): pressures[k] = b_k P_A / A / 1e6 + N(0, sigma),
// MPa, except where override(k, t) returns a value (a stuck piston).
struct PressureSeries {
  std::vector<double> t_s;
  std::vector<std::vector<double>> p_mpa;  // [sample][cylinder]
};
inline PressureSeries trip_pressures(const std::vector<double>& b, double t_end_s, double rate_hz,
                                     double sigma_mpa, unsigned seed, double payload_kg = 0,
                                     std::function<std::optional<double>(std::size_t, double)> override = {}) {
  const auto profile = model::SpeedProfile::trapezoidal(paper_trip_profile());
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_mpa);
  PressureSeries s;
  for (int i = 0; i / rate_hz < t_end_s; ++i) {
    const double t = i / rate_hz;
    const double pa = paper_mean_tension_n(profile, t, payload_kg) / kPaperAreaM2 / 1e6;
    std::vector<double> p;
    for (std::size_t k = 0; k < b.size(); ++k) {
      std::optional<double> stuck = override ? override(k, t) : std::nullopt;
      p.push_back(stuck.value_or(b[k] * pa) + noise(rng));
    }
    s.t_s.push_back(t);
    s.p_mpa.push_back(std::move(p));
  }
  return s;
}

}  // namespace catenary::testing
