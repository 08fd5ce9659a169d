#include "catenary/web/resonance_view.h"

#include <algorithm>
#include <cmath>

#include "catenary/model/natural_frequencies.h"

namespace catenary::web {

BRange view_range(double b_min, double b_max, double critical_b) {
  if (b_min > b_max) std::swap(b_min, b_max);
  BRange r{std::min(b_min - 0.1, 0.9), std::max(b_max + 0.1, 1.1)};
  const double floor_b = critical_b * 1.02;
  if (r.lo < floor_b) r.lo = floor_b;
  if (r.hi <= r.lo) r.hi = r.lo + 0.2;
  return r;
}

double tension_for_frequency_n(int mode, double f_hz, double speed_m_per_s, double density_kg_per_m,
                               double length_m) {
  const double h = length_m * f_hz / mode;
  const double u = h + std::sqrt(h * h + speed_m_per_s * speed_m_per_s);
  return density_kg_per_m * u * u;
}

ResonanceView resonance_view(const ResonanceInput& in) {
  ResonanceView v;
  const double rho = in.hoist.main_rope_density_kg_per_m;
  const double length = in.hoist.catenary_length_m;
  const double p_a = in.mean_tension_n;
  const double c = in.speed_m_per_s;
  if (!(p_a > 0) || !(length > 0) || !(rho > 0) || !std::isfinite(c)) return v;
  v.valid = true;
  v.b_now = in.b_now;
  v.b_min = std::min(in.b_min, in.b_max);
  v.b_max = std::max(in.b_min, in.b_max);
  v.range = view_range(v.b_min, v.b_max, rho * c * c / p_a);
  auto f = [&](int mode, double b) { return model::exact_natural_frequency_hz(mode, b * p_a, c, rho, length); };
  const int points = std::max(2, in.points);
  for (int i = 0; i < points; ++i) {
    const double b = v.range.lo + (v.range.hi - v.range.lo) * i / (points - 1);
    v.b.push_back(b);
    v.f1_hz.push_back(f(1, b));
    v.f2_hz.push_back(f(2, b));
  }
  v.f1_now_hz = f(1, in.b_now);
  v.f2_now_hz = f(2, in.b_now);
  std::vector<int> orders = in.harmonic_orders;
  std::sort(orders.begin(), orders.end());
  orders.erase(std::unique(orders.begin(), orders.end()), orders.end());
  if (in.rotation_hz > 0) {
    for (int m : orders) {
      if (m < 1) continue;
      const double hz = m * in.rotation_hz;
      v.excitation.push_back({m, hz});
      for (int mode = 1; mode <= 2; ++mode) {
        const double b = tension_for_frequency_n(mode, hz, c, rho, length) / p_a;
        if (b >= v.range.lo && b <= v.range.hi) v.crossings.push_back({mode, m, b, hz});
      }
    }
  }
  std::sort(v.crossings.begin(), v.crossings.end(), [](const Crossing& a, const Crossing& b) { return a.b < b.b; });
  return v;
}

}  // namespace catenary::web
