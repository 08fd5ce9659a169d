#include "catenary/model/band_samples.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"

namespace catenary::model {

std::vector<double> band_samples(const HoistParameters& h, const TripProfile& trip, double payload_kg, double b_lo,
                                 double b_hi, int even_points, const std::vector<int>& orders) {
  std::vector<double> b;
  const double lo = std::min(b_lo, b_hi), hi = std::max(b_lo, b_hi);
  const int points = std::max(1, even_points);
  for (int i = 0; i < points; ++i) b.push_back(points == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (points - 1));
  // The cruise's speed and where it starts and ends (a triangular trip: its top speed).
  const double a1 = trip.acceleration_m_per_s2, a2 = trip.deceleration_m_per_s2;
  const double c = top_speed_m_per_s(trip);
  const double start = std::min(0.5, c * c / (2 * a1) / trip.distance_m);
  const double end = std::max(0.5, 1 - c * c / (2 * a2) / trip.distance_m);
  const double f_rot = rotation_frequency_hz(c, h.wheel_radius_m);
  std::vector<int> m = orders;
  std::sort(m.begin(), m.end());
  m.erase(std::unique(m.begin(), m.end()), m.end());
  for (double fraction : {start, 0.5, end}) {
    const double p_a = cruise_mean_tension_n(h, trip, payload_kg, fraction);
    if (!(p_a > 0)) continue;
    for (int order : m) {
      if (order < 1) continue;
      for (int n = 1; n <= kBandSampleModes; ++n) {
        const double p = tension_for_frequency_n(n, order * f_rot, c, h.main_rope_density_kg_per_m, h.catenary_length_m);
        const double b_res = p / p_a;
        if (b_res > lo && b_res < hi) b.push_back(b_res);
      }
    }
  }
  std::sort(b.begin(), b.end());
  // Values closer than 1e-9 of b are one.
  b.erase(std::unique(b.begin(), b.end(), [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::abs(y); }),
          b.end());
  return b;
}

std::vector<double> worst_first(std::vector<double> samples, const HoistParameters& h, const TripProfile& trip,
                                double payload_kg, const std::vector<int>& orders) {
  const double c = top_speed_m_per_s(trip);
  const double f_rot = rotation_frequency_hz(c, h.wheel_radius_m);
  const double p_a = cruise_mean_tension_n(h, trip, payload_kg, 0.5);
  if (!(f_rot > 0 && p_a > 0)) return samples;
  auto detuning = [&](double b) {
    double d = std::numeric_limits<double>::infinity();
    for (int order : orders) {
      if (order < 1) continue;
      const double f_ex = order * f_rot;
      for (int n = 1; n <= kBandSampleModes; ++n) {
        const double f = exact_natural_frequency_hz(n, b * p_a, c, h.main_rope_density_kg_per_m, h.catenary_length_m);
        if (std::isfinite(f)) d = std::min(d, std::abs(f - f_ex) / f_ex);
      }
    }
    return d;
  };
  std::vector<std::pair<double, double>> keyed;
  for (double b : samples) keyed.push_back({detuning(b), b});
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (size_t i = 0; i < keyed.size(); ++i) samples[i] = keyed[i].second;
  return samples;
}

}  // namespace catenary::model
