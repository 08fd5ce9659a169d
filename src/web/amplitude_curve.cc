#include "catenary/web/amplitude_curve.h"

#include <algorithm>
#include <cmath>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/resonance_curve.h"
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

// The model's resonance curve (model/resonance_curve.h: the fast trip per b), the same
// function catenary-sim curve and the history run, so that the page shows their curve. A b at
// which the cruise reaches the critical speed has no linear response: that point alone is
// marked, the others are computed.
AmplitudeCurve amplitude_curve(const AmplitudeCurveInput& in) {
  AmplitudeCurve out;
  out.ok = true;
  const double p_a = model::cruise_mean_tension_n(in.hoist, in.trip, in.payload_kg);
  const double rho = in.hoist.main_rope_density_kg_per_m;
  const double c = model::top_speed_m_per_s(in.trip);
  model::CurveRequest r;
  r.hoist = in.hoist;
  r.trip = in.trip;
  r.payload_kg = in.payload_kg;
  r.drum = model::GrooveExcitation(in.drum);
  r.sheave = model::GrooveExcitation(in.sheave);
  r.settings.mode_count = in.settings.mode_count;
  r.settings.damping_ratio = in.settings.damping_ratio;
  r.settings.output_position = in.settings.output_position;
  r.settings.newmark_time_step_s = in.settings.time_step_s;
  std::vector<size_t> computed;  // indices into in.b of the points below the critical speed
  for (size_t i = 0; i < in.b.size(); ++i) {
    AmplitudePoint p;
    p.b = in.b[i];
    p.f1_hz = model::exact_natural_frequency_hz(1, p.b * p_a, c, rho, in.hoist.catenary_length_m);
    // The linear model holds only below the critical speed c^2 < P/rho.
    if (!(p.b * p_a > rho * c * c)) {
      p.message = "the cruise speed reaches the critical speed sqrt(P/rho)";
    } else {
      r.imbalances.push_back(p.b);
      computed.push_back(i);
    }
    out.points.push_back(std::move(p));
  }
  if (!r.imbalances.empty()) {
    const model::ResonanceCurve curve = model::resonance_curve(r);
    if (!curve.ok) {
      out.ok = false;
      out.message = curve.message;
      for (size_t i : computed) out.points[i].message = curve.message;
      return out;
    }
    out.runs = int(curve.points.size());
    for (size_t j = 0; j < computed.size(); ++j) {
      AmplitudePoint& p = out.points[computed[j]];
      p.ok = true;
      p.max_amplitude_mm = curve.points[j].max_amplitude_m * 1e3;
      p.f1_hz = curve.points[j].f1_hz;
    }
  }
  for (const AmplitudePoint& p : out.points) {
    if (!p.ok) {
      out.ok = false;
      out.message = "at b = " + std::to_string(p.b) + ": " + p.message;
      break;
    }
  }
  return out;
}

}  // namespace catenary::web
