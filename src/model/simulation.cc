#include "catenary/model/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "catenary/model/spectrum_peak.h"
#include "catenary/model/tension.h"
#include "trip_instants.h"

namespace catenary::model {

std::string SimulationSettings::validate() const {
  if (mode_count < 1 || mode_count > 256) return "mode count must be 1..256";
  if (!(time_step_s > 0) || !std::isfinite(time_step_s)) return "time step must be > 0 s";
  if (!(damping_ratio >= 0) || damping_ratio >= 1) return "damping ratio must be in [0, 1)";
  if (!(output_position >= 0 && output_position <= 1)) return "output position must be in [0, 1] of L";
  return {};
}

SimulationResult simulate_trip(const CatenaryCase& c, const SimulationSettings& st) {
  SimulationResult result;
  if (std::string why = st.validate(); !why.empty()) {
    result.message = why;
    return result;
  }
  const HoistParameters& h = c.hoist;
  const double length = h.catenary_length_m;
  const double x_out = st.output_position * length;
  TripInstants instants(h, c.trip, c.speed, c.imbalance, c.payload_kg, c.drum, c.sheave);
  auto instant_at = [&](double t) { return instants.at(t); };

  const GalerkinBasis basis(st.mode_count, length, h.main_rope_density_kg_per_m);
  NewmarkIntegrator integrator(basis, st.time_step_s, st.damping_ratio);
  integrator.set_output_position(x_out);

  const double t0 = c.speed.start_s();
  const long steps = std::lround(c.speed.duration_s() / st.time_step_s);
  result.steady_interval = c.speed.longest_steady_interval(st.steady_accel_tolerance_m_per_s2);
  std::vector<double> steady_y;
  result.min_tension_n = std::numeric_limits<double>::infinity();
  result.max_tension_n = -std::numeric_limits<double>::infinity();
  if (st.record_series) {
    for (auto* v : {&result.series.t_s, &result.series.speed_m_per_s, &result.series.tension_n,
                    &result.series.e1_m, &result.series.e2_m, &result.series.y_m})
      v->reserve(static_cast<size_t>(steps + 1));
  }

  // The response holds nothing above the highest mode kept (~25 Hz at N = 16 here), so the
  // spectrum for the dominant frequency is taken at >= 100 Hz: every stride-th step.
  const long stride = std::max<long>(1, static_cast<long>(0.01 / st.time_step_s));
  long until_sample = 0;  // steps to the next spectrum sample (a countdown, not step % stride)
  auto observe = [&](double t, const Instant& in) {
    const double w = x_out / length;
    const double y = integrator.modal_displacement_at_output_m() +
                     in.e1.displacement_m * (1 - w) + in.e2.displacement_m * w;
    if (!std::isfinite(y)) return false;
    if (std::abs(y) > result.max_abs_displacement_m) {
      result.max_abs_displacement_m = std::abs(y);
      result.time_of_max_s = t;
    }
    result.min_tension_n = std::min(result.min_tension_n, in.span.tension_n);
    result.max_tension_n = std::max(result.max_tension_n, in.span.tension_n);
    if (until_sample-- == 0) {
      until_sample = stride - 1;
      if (result.steady_interval && t >= result.steady_interval->start_s &&
          t <= result.steady_interval->end_s)
        steady_y.push_back(y);
    }
    if (st.record_series) {
      result.series.t_s.push_back(t);
      result.series.speed_m_per_s.push_back(in.span.speed_m_per_s);
      result.series.tension_n.push_back(in.span.tension_n);
      result.series.e1_m.push_back(in.e1.displacement_m);
      result.series.e2_m.push_back(in.e2.displacement_m);
      result.series.y_m.push_back(y);
    }
    return true;
  };

  Instant in = instant_at(t0);
  if (!(in.span.tension_n > 0)) {
    result.message = "rope tension is not positive at the start of the trip";
    return result;
  }
  integrator.start(in.span, in.e1, in.e2);
  observe(t0, in);
  for (long k = 1; k <= steps; ++k) {
    const double t = t0 + double(k) * st.time_step_s;
    in = instant_at(t);
    integrator.step(in.span, in.e1, in.e2);
    if (!observe(t, in)) {
      result.message = "the response diverged at t = " + std::to_string(t) + " s";
      result.solver = integrator.stats();
      return result;
    }
  }
  result.solver = integrator.stats();
  if (steady_y.size() >= 8) {
    result.dominant_frequency_hz = dominant_frequency_hz(steady_y, st.time_step_s * double(stride));
  }
  result.ok = true;
  return result;
}

}  // namespace catenary::model
