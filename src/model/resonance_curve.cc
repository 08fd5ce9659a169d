#include "catenary/model/resonance_curve.h"

#include <algorithm>
#include <cmath>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "trip_evaluator.h"

namespace catenary::model {

std::vector<double> imbalance_grid(double from, double to, double step) {
  std::vector<double> b;
  if (!(step > 0) || !(to >= from) || !std::isfinite(from) || !std::isfinite(to)) return b;
  const long count = long(std::floor((to - from) / step + 1e-6)) + 1;
  for (long i = 0; i < count; ++i) b.push_back(from + double(i) * step);
  return b;
}

ResonanceCurve resonance_curve(const CurveRequest& r) {
  ResonanceCurve curve;
  if (r.imbalances.empty()) {
    curve.message = "the curve needs at least one b";
    return curve;
  }
  const auto [lo_it, hi_it] = std::minmax_element(r.imbalances.begin(), r.imbalances.end());
  std::string error;
  const auto eval = TripEvaluator::make(r.hoist, r.trip, r.payload_kg, r.drum, r.sheave, r.settings, r.evaluation,
                                        *lo_it, *hi_it, nullptr, &error, nullptr);
  if (!eval) {
    curve.message = error;
    return curve;
  }
  const double p_a = cruise_mean_tension_n(r.hoist, r.trip, r.payload_kg);
  const double c = top_speed_m_per_s(r.trip);
  for (double b : r.imbalances) {
    const TripEvaluator::Outcome o = eval->run(b);
    if (!o.ok) {
      curve.message = "at b = " + std::to_string(b) + ": " + o.message;
      return curve;
    }
    curve.points.push_back({b, o.max_m, exact_natural_frequency_hz(1, b * p_a, c, r.hoist.main_rope_density_kg_per_m,
                                                                   r.hoist.catenary_length_m),
                            o.time_s, o.phase});
  }
  curve.ok = true;
  return curve;
}

}  // namespace catenary::model
