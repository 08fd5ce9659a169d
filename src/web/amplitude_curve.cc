#include "catenary/web/amplitude_curve.h"

#include <algorithm>
#include <cmath>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "catenary/web/resonance_view.h"

namespace catenary::web {

std::vector<double> curve_b_values(const AmplitudeCurveInput& in, double lo, double hi, int points) {
  std::vector<double> b;
  points = std::max(points, 2);
  for (int i = 0; i < points; ++i) b.push_back(lo + (hi - lo) * i / (points - 1));
  const double p_a = model::cruise_mean_tension_n(in.hoist, in.trip, in.payload_kg);
  const double c = in.trip.cruise_speed_m_per_s;
  const double f_rot = model::rotation_frequency_hz(c, in.hoist.wheel_radius_m);
  std::vector<int> orders;
  for (const auto& h : in.sheave) orders.push_back(h.order);
  for (const auto& h : in.drum) orders.push_back(h.order);
  for (int m : orders) {
    for (int mode = 1; mode <= 2; ++mode) {
      const double b_res = tension_for_frequency_n(mode, m * f_rot, c, in.hoist.main_rope_density_kg_per_m,
                                                   in.hoist.catenary_length_m) / p_a;
      if (b_res > lo && b_res < hi) b.push_back(b_res);
    }
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end(), [](double x, double y) { return std::abs(x - y) < 1e-9; }), b.end());
  return b;
}

AmplitudeCurve amplitude_curve(const AmplitudeCurveInput& in) {
  AmplitudeCurve out;
  out.ok = true;
  model::SimulationSettings st = in.settings;
  st.record_series = false;
  const double p_a = model::cruise_mean_tension_n(in.hoist, in.trip, in.payload_kg);
  const double rho = in.hoist.main_rope_density_kg_per_m;
  const double c = in.trip.cruise_speed_m_per_s;
  model::CatenaryCase cc;
  cc.hoist = in.hoist;
  cc.trip = in.trip;
  cc.speed = model::SpeedProfile::trapezoidal(in.trip);
  cc.payload_kg = in.payload_kg;
  cc.drum = model::GrooveExcitation(in.drum);
  cc.sheave = model::GrooveExcitation(in.sheave);
  for (double b : in.b) {
    AmplitudePoint p;
    p.b = b;
    p.f1_hz = model::exact_natural_frequency_hz(1, b * p_a, c, rho, in.hoist.catenary_length_m);
    if (!(b * p_a > rho * c * c)) {
      // The linear model holds only below the critical speed c^2 < P/rho.
      p.message = "the cruise speed reaches the critical speed sqrt(P/rho)";
    } else {
      cc.imbalance = b;
      const model::SimulationResult s = model::simulate_trip(cc, st);
      ++out.runs;
      p.ok = s.ok;
      p.message = s.message;
      p.max_amplitude_mm = s.max_abs_displacement_m * 1e3;
    }
    if (!p.ok && out.ok) {
      out.ok = false;
      out.message = "at b = " + std::to_string(b) + ": " + p.message;
    }
    out.points.push_back(std::move(p));
  }
  return out;
}

}  // namespace catenary::web
