#include "catenary/service/prediction.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"

namespace catenary::service {

namespace {

// Mean tension at cruise (a = 0) halfway along the trip, N.
double cruise_mean_tension_n(const PredictionRequest& r) {
  const double s_mid = 0.5 * r.trip.distance_m *
                       (r.trip.direction == model::TripDirection::kDescending ? 1 : -1);
  return model::mean_rope_tension_n(r.hoist, r.payload_kg,
                                    model::hanging_length_m(r.hoist, r.trip, s_mid), 0.0);
}

// P such that the exact f_n equals f at speed c: with u = sqrt(P/rho),
// f = n (u^2 - c^2) / (2 L u)  =>  u = L f / n + sqrt((L f / n)^2 + c^2).
double tension_for_frequency_n(int n, double f_hz, double c, double rho, double length) {
  const double h = length * f_hz / n;
  const double u = h + std::sqrt(h * h + c * c);
  return rho * u * u;
}

}  // namespace

std::vector<double> band_samples(const PredictionRequest& r, const CatenaryPredictionInput& cat) {
  std::vector<double> b;
  const double lo = std::min(cat.imbalance_min, cat.imbalance_max);
  const double hi = std::max(cat.imbalance_min, cat.imbalance_max);
  const int points = std::max(1, r.band_points);
  for (int i = 0; i < points; ++i)
    b.push_back(points == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (points - 1));
  const double p_a = cruise_mean_tension_n(r);
  const double c = r.trip.cruise_speed_m_per_s;
  const double f_rot = model::rotation_frequency_hz(c, r.hoist.wheel_radius_m);
  std::vector<int> orders;
  for (const auto& h : cat.sheave) orders.push_back(h.order);
  for (const auto& h : r.drum) orders.push_back(h.order);
  for (int m : orders) {
    for (int n = 1; n <= 2; ++n) {
      const double p = tension_for_frequency_n(n, m * f_rot, c, r.hoist.main_rope_density_kg_per_m,
                                               r.hoist.catenary_length_m);
      const double b_res = p / p_a;
      if (b_res > lo && b_res < hi) b.push_back(b_res);
    }
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

PredictionResult predict(const PredictionRequest& r) {
  PredictionResult result;
  result.sequence = r.sequence;
  result.t_s = r.t_s;
  result.ok = true;
  model::SimulationSettings st = r.settings;
  st.record_series = false;
  const double p_a = cruise_mean_tension_n(r);
  for (const CatenaryPredictionInput& cat : r.catenaries) {
    CatenaryPrediction out;
    out.catenary = cat.catenary;
    model::CatenaryCase cc;
    cc.hoist = r.hoist;
    cc.trip = r.trip;
    cc.speed = model::SpeedProfile::trapezoidal(r.trip);
    cc.payload_kg = r.payload_kg;
    cc.drum = model::GrooveExcitation(r.drum);
    cc.sheave = model::GrooveExcitation(cat.sheave);
    out.ok = true;
    const double rho = r.hoist.main_rope_density_kg_per_m;
    const double c = r.trip.cruise_speed_m_per_s;
    for (double b : band_samples(r, cat)) {
      cc.imbalance = b;
      // The linear model holds only below the critical speed c^2 < P/rho (f1 > 0).
      if (!(b * p_a > rho * c * c)) {
        out.ok = false;
        out.message = "catenary " + std::to_string(cat.catenary) + "# at b = " + std::to_string(b) +
                      ": the cruise speed reaches the critical speed sqrt(P/rho)";
        break;
      }
      const model::SimulationResult s = model::simulate_trip(cc, st);
      ++out.runs;
      if (!s.ok) {
        out.ok = false;
        out.message = "catenary " + std::to_string(cat.catenary) + "# at b = " + std::to_string(b) + ": " + s.message;
        break;
      }
      if (out.runs == 1 || s.max_abs_displacement_m > out.max_amplitude_m) {
        out.max_amplitude_m = s.max_abs_displacement_m;
        out.imbalance_at_max = b;
        out.time_of_max_s = s.time_of_max_s;
        out.dominant_hz = s.dominant_frequency_hz;
        out.f1_hz_at_max = model::exact_natural_frequency_hz(
            1, b * p_a, r.trip.cruise_speed_m_per_s, r.hoist.main_rope_density_kg_per_m,
            r.hoist.catenary_length_m);
      }
    }
    if (!out.ok) {
      result.ok = false;
      result.message = out.message;
    }
    result.catenaries.push_back(out);
  }
  return result;
}

}  // namespace catenary::service
