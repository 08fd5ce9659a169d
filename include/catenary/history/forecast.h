// The forecast of each rope's share (docs/history.md, "Forecast"): a straight line through
// its imbalance factor b over the recent trips (least squares, against the trip number and
// against time), extrapolated to
//   - the resonance b: the b at which f_1 or f_2 of the exact travelling string,
//       f_n = n (P/rho - c^2) / (2 L sqrt(P/rho)),  P = b P_A,
//     meets a harmonic m f_rot present at the rope's sheave or the drum, f_rot = c/(2 pi R),
//     c the hoist's cruise speed and P_A the mean rope tension at cruise;
//   - the regulation's limit, |b - 1| = limit_pct / 100.
// Trips and hours until the line gets there, with a standard deviation from the fit's
// residuals (the inverse-prediction variance); null when the rope is not approaching (too
// few trips, a slope not distinguishable from zero, or pointing away). Pure: no I/O.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace catenary::history {

// One trip of one rope.
struct TrendPoint {
  double trip = 0;   // trip number (any increasing count; the store's id)
  double t_s = 0;    // the trip's end, epoch s
  double b = 0;      // the trip's mean imbalance factor
};

// Where the hoist runs: each operating point has its own resonance b (a full conveyance
// raises P_A, and the b at which f_1 meets a harmonic falls).
struct OperatingPoint {
  std::string label;             // "empty", "full"
  double mean_tension_n = 0;     // P_A at cruise
  double speed_m_per_s = 0;      // cruise speed c
};

struct ForecastModel {
  double density_kg_per_m = 0;   // rho of a main rope
  double length_m = 0;           // L, the catenary's free span
  double wheel_radius_m = 0;     // R of the head sheaves and drum
  std::vector<OperatingPoint> points;
  double limit_pct = 10;         // |b - 1| allowed by the regulation
  int modes = 2;                 // f_1..f_modes are matched against the harmonics
  std::string check() const;
};

struct RopeInput {
  int rope = 0;
  std::vector<TrendPoint> points;     // ascending trip
  std::vector<int> present_harmonics; // orders m present at its sheave or the drum
};

struct ForecastOptions {
  std::size_t window_trips = 10;  // the newest this many trips make the trend
  std::size_t min_trips = 4;      // fewer: no forecast
  double min_slope_sigmas = 3;    // |slope| must exceed this many standard deviations
  double horizon_trips = 10000;   // farther than this: not approaching
  std::string check() const;
};

// One target of the extrapolation.
struct Crossing {
  double b = 0;                    // where
  double trips = 0, trips_sigma = 0;
  std::optional<double> hours, hours_sigma;   // from the fit against time (null with < 2 distinct times)
  std::string label;               // e.g. "f1 = 2 x f_rot (empty)" or "b = 0.9"
  int mode = 0, harmonic = 0;      // 0 for the limit
};

struct RopeForecast {
  int rope = 0;
  std::size_t trips_used = 0;
  std::optional<double> b_now;               // the line at the newest trip
  std::optional<double> b_per_trip, b_per_trip_sigma;
  std::optional<double> b_per_hour;
  std::optional<Crossing> resonance;         // the first resonance b ahead; null: not approaching
  std::optional<Crossing> limit;             // the regulation's limit ahead
  std::string reason;                        // why a crossing is null ("" when both set)
};

struct Forecast {
  double t_s = 0;              // the newest trip's end
  std::vector<RopeForecast> ropes;
};

// b at which mode n meets the frequency `excitation_hz` at tension b P_A and speed c: from
// f = n (v^2 - c^2) / (2 L v), v = sqrt(b P_A / rho), v = (L f + sqrt((L f)^2 + n^2 c^2)) / n.
double resonance_imbalance(int mode, double excitation_hz, double mean_tension_n, double speed_m_per_s,
                           double density_kg_per_m, double length_m);

// Least squares y = a + s (x - x_mean): slope, its standard deviation and the residual one.
struct LineFit {
  bool ok = false;
  std::size_t n = 0;
  double x_mean = 0, y_mean = 0, sxx = 0;
  double slope = 0, slope_sigma = 0, residual_sigma = 0;
  double at(double x) const { return y_mean + slope * (x - x_mean); }
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

Forecast forecast(const std::vector<RopeInput>& ropes, const ForecastModel& model, const ForecastOptions& options);

}  // namespace catenary::history
