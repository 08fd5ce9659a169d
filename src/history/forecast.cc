#include "catenary/history/forecast.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace catenary::history {

namespace {

constexpr double kSecondsPerHour = 3600.0;

bool positive(double v) { return std::isfinite(v) && v > 0; }

// Trips (or hours) from x_last until the line reaches `target`, with its standard deviation:
// D = (target - y(x_last)) / s and, by the delta method on the fit (the classical inverse
// prediction), sigma_D = (sigma / |s|) sqrt(1/n + (x_last - x_mean + D)^2 / Sxx).
std::pair<double, double> to_target(const LineFit& f, double x_last, double target) {
  const double d = (target - f.at(x_last)) / f.slope;
  const double u = x_last - f.x_mean + d;
  const double sigma = f.residual_sigma / std::abs(f.slope) *
                       std::sqrt(1.0 / static_cast<double>(f.n) + u * u / f.sxx);
  return {d, sigma};
}

std::string describe_resonance(int mode, int harmonic, const std::string& point) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "f%d = %d x f_rot%s%s%s", mode, harmonic, point.empty() ? "" : " (",
                point.c_str(), point.empty() ? "" : ")");
  return buf;
}

}  // namespace

std::string ForecastModel::check() const {
  if (!positive(density_kg_per_m)) return "forecast model: the rope density must be > 0 kg/m";
  if (!positive(length_m)) return "forecast model: the catenary length must be > 0 m";
  if (!positive(wheel_radius_m)) return "forecast model: the wheel radius must be > 0 m";
  if (!(std::isfinite(limit_pct) && limit_pct > 0 && limit_pct < 100)) return "forecast model: limit_pct must be in (0, 100)";
  if (modes < 1 || modes > 10) return "forecast model: modes must be in 1..10";
  for (const OperatingPoint& p : points)
    if (!positive(p.mean_tension_n) || !positive(p.speed_m_per_s))
      return "forecast model: operating point \"" + p.label + "\" needs a tension > 0 N and a speed > 0 m/s";
  return {};
}

std::string ForecastOptions::check() const {
  if (min_trips < 3) return "forecast min_trips: expected at least 3 (a line and its scatter)";
  if (window_trips < min_trips) return "forecast window_trips: expected at least min_trips";
  if (!(std::isfinite(min_slope_sigmas) && min_slope_sigmas >= 0)) return "forecast min_slope_sigmas: expected a number >= 0";
  if (!positive(horizon_trips)) return "forecast horizon_trips: expected a number > 0";
  return {};
}

double resonance_imbalance(int mode, double excitation_hz, double mean_tension_n, double speed_m_per_s,
                           double density_kg_per_m, double length_m) {
  const double n = mode;
  const double lf = length_m * excitation_hz;
  const double v = (lf + std::sqrt(lf * lf + n * n * speed_m_per_s * speed_m_per_s)) / n;  // wave speed, m/s
  return density_kg_per_m * v * v / mean_tension_n;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  f.n = x.size();
  if (f.n < 2 || y.size() != f.n) return f;
  for (size_t i = 0; i < f.n; ++i) f.x_mean += x[i], f.y_mean += y[i];
  f.x_mean /= static_cast<double>(f.n);
  f.y_mean /= static_cast<double>(f.n);
  double sxy = 0;
  for (size_t i = 0; i < f.n; ++i) {
    f.sxx += (x[i] - f.x_mean) * (x[i] - f.x_mean);
    sxy += (x[i] - f.x_mean) * (y[i] - f.y_mean);
  }
  if (!(f.sxx > 0)) return f;
  f.slope = sxy / f.sxx;
  double ss = 0;
  for (size_t i = 0; i < f.n; ++i) {
    const double r = y[i] - f.at(x[i]);
    ss += r * r;
  }
  f.residual_sigma = f.n > 2 ? std::sqrt(ss / static_cast<double>(f.n - 2)) : 0;
  f.slope_sigma = f.residual_sigma / std::sqrt(f.sxx);
  f.ok = std::isfinite(f.slope);
  return f;
}

Forecast forecast(const std::vector<RopeInput>& ropes, const ForecastModel& model, const ForecastOptions& options) {
  Forecast out;
  for (const RopeInput& in : ropes) {
    RopeForecast rf;
    rf.rope = in.rope;
    const size_t first = in.points.size() > options.window_trips ? in.points.size() - options.window_trips : 0;
    std::vector<double> xs, ts, bs;
    for (size_t i = first; i < in.points.size(); ++i) {
      xs.push_back(in.points[i].trip);
      ts.push_back(in.points[i].t_s / kSecondsPerHour);
      bs.push_back(in.points[i].b);
    }
    if (!in.points.empty()) out.t_s = std::max(out.t_s, in.points.back().t_s);
    rf.trips_used = xs.size();
    if (xs.size() < options.min_trips) {
      rf.reason = "too few trips (" + std::to_string(xs.size()) + " of " + std::to_string(options.min_trips) + ")";
      out.ropes.push_back(rf);
      continue;
    }
    const LineFit by_trip = fit_line(xs, bs);
    const LineFit by_time = fit_line(ts, bs);
    if (!by_trip.ok) {
      rf.reason = "no trend (the trips have one number)";
      out.ropes.push_back(rf);
      continue;
    }
    const double x_last = xs.back(), t_last = ts.back();
    rf.b_now = by_trip.at(x_last);
    rf.b_per_trip = by_trip.slope;
    rf.b_per_trip_sigma = by_trip.slope_sigma;
    if (by_time.ok) rf.b_per_hour = by_time.slope;
    if (by_trip.slope == 0 || std::abs(by_trip.slope) < options.min_slope_sigmas * by_trip.slope_sigma) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "no significant trend (%.2g +- %.2g per trip)", by_trip.slope, by_trip.slope_sigma);
      rf.reason = buf;
      out.ropes.push_back(rf);
      continue;
    }
    auto crossing = [&](double target) -> std::optional<Crossing> {
      auto [d, sd] = to_target(by_trip, x_last, target);
      if (!(d > 0) || d > options.horizon_trips) return std::nullopt;
      Crossing c;
      c.b = target;
      c.trips = d;
      c.trips_sigma = sd;
      if (by_time.ok && by_time.slope * by_trip.slope > 0) {
        auto [h, sh] = to_target(by_time, t_last, target);
        if (h > 0) c.hours = h, c.hours_sigma = sh;
      }
      return c;
    };
    // Resonance: the first (n, m, point) the line meets ahead.
    for (const OperatingPoint& p : model.points) {
      const double f_rot = p.speed_m_per_s / (2 * std::numbers::pi * model.wheel_radius_m);
      for (int n = 1; n <= model.modes; ++n) {
        for (int m : in.present_harmonics) {
          if (m < 1) continue;
          const double b_star = resonance_imbalance(n, m * f_rot, p.mean_tension_n, p.speed_m_per_s,
                                                    model.density_kg_per_m, model.length_m);
          auto c = crossing(b_star);
          if (!c || (rf.resonance && rf.resonance->trips <= c->trips)) continue;
          c->mode = n;
          c->harmonic = m;
          c->label = describe_resonance(n, m, p.label);
          rf.resonance = c;
        }
      }
    }
    // The regulation's limit in the direction of the trend; beyond it already: 0 trips.
    const double limit_b = 1 + (by_trip.slope > 0 ? 1 : -1) * model.limit_pct / 100;
    if (by_trip.slope > 0 ? *rf.b_now >= limit_b : *rf.b_now <= limit_b) {
      Crossing c;
      c.b = limit_b;
      c.hours = 0;
      c.hours_sigma = 0;
      rf.limit = c;
    } else {
      rf.limit = crossing(limit_b);
    }
    if (rf.limit) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "b = %.3g", limit_b);
      rf.limit->label = buf;
    }
    if (!rf.resonance) rf.reason = in.present_harmonics.empty() ? "no harmonic present at its sheave or the drum"
                                                                 : "no resonance ahead of the trend";
    out.ropes.push_back(rf);
  }
  return out;
}

}  // namespace catenary::history
