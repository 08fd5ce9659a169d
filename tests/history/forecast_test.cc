// The forecast against exact answers: the resonance b against the exact string frequency,
// a noiseless line's trips to the target, the uncertainty against the scatter, nulls when not
// approaching; on the paper's hoist and on a second one.
#include "catenary/history/forecast.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "catenary/model/natural_frequencies.h"

namespace catenary::history {
namespace {

// The paper's hoist (Table 3): rho 7.86 kg/m, L 43.74 m, R 2.25 m, P_A 129.5 kN empty, 9.47 m/s.
ForecastModel paper_model() {
  ForecastModel m;
  m.density_kg_per_m = 7.86;
  m.length_m = 43.74;
  m.wheel_radius_m = 2.25;
  m.points = {{"empty", 129500, 9.47}};
  return m;
}

// Another hoist: 6 ropes of 4.2 kg/m, a 61 m span, R 1.6 m, 88 kN per rope at 12 m/s.
ForecastModel other_model() {
  ForecastModel m;
  m.density_kg_per_m = 4.2;
  m.length_m = 61;
  m.wheel_radius_m = 1.6;
  m.points = {{"full", 88000, 12}};
  m.limit_pct = 8;
  return m;
}

double f_rot(const ForecastModel& m) { return m.points[0].speed_m_per_s / (2 * std::numbers::pi * m.wheel_radius_m); }

RopeInput line(int rope, double b0, double per_trip, int trips, std::vector<int> harmonics, double noise = 0) {
  RopeInput in;
  in.rope = rope;
  in.present_harmonics = std::move(harmonics);
  for (int i = 0; i < trips; ++i) {
    // A deterministic +-noise pattern that sums to zero over pairs.
    const double e = noise * (i % 2 ? 1 : -1);
    in.points.push_back({static_cast<double>(i + 1), 1765650000.0 + 360.0 * i, b0 + per_trip * i + e});
  }
  return in;
}

TEST(Forecast, TheResonanceImbalanceMakesTheExactFrequencyMeetTheHarmonic) {
  for (const ForecastModel& m : {paper_model(), other_model()}) {
    const OperatingPoint& p = m.points[0];
    for (int n : {1, 2}) {
      for (int h : {1, 2, 3}) {
        const double target = h * f_rot(m);
        const double b = resonance_imbalance(n, target, p.mean_tension_n, p.speed_m_per_s, m.density_kg_per_m, m.length_m);
        const double f = model::exact_natural_frequency_hz(n, b * p.mean_tension_n, p.speed_m_per_s, m.density_kg_per_m, m.length_m);
        // Closed form against the model's own formula: rounding only.
        EXPECT_NEAR(f, target, 1e-12 * target) << "n " << n << " m " << h;
      }
    }
  }
  // The paper's case: f1 meets the 2nd harmonic (1.340 Hz) near b = 0.845 (docs/model.md: f1 is
  // 1.352 Hz at b = 0.86 and 1.459 Hz at b = 1).
  const ForecastModel m = paper_model();
  const double b = resonance_imbalance(1, 2 * f_rot(m), 129500, 9.47, 7.86, 43.74);
  EXPECT_GT(b, 0.83);
  EXPECT_LT(b, 0.86);
}

TEST(Forecast, ANoiselessLineReachesResonanceAndTheLimitWhereTheLineSays) {
  for (const ForecastModel& m : {paper_model(), other_model()}) {
    const RopeInput in = line(3, 1.0, -0.01, 8, {1, 2});
    const Forecast f = forecast({in}, m, {});
    ASSERT_EQ(f.ropes.size(), 1u);
    const RopeForecast& r = f.ropes[0];
    ASSERT_TRUE(r.b_per_trip);
    EXPECT_NEAR(*r.b_per_trip, -0.01, 1e-12);
    EXPECT_NEAR(*r.b_now, 0.93, 1e-12);
    // The first crossing ahead: the nearest b below 0.93 at which f1 or f2 meets f_rot or
    // 2 f_rot (the paper's hoist: f1 onto 2 f_rot; the other: f2 onto f_rot).
    const OperatingPoint& p = m.points[0];
    double best = 1e9;
    for (int n : {1, 2}) {
      for (int h : {1, 2}) {
        const double b = resonance_imbalance(n, h * f_rot(m), p.mean_tension_n, p.speed_m_per_s, m.density_kg_per_m, m.length_m);
        if (b < 0.93) best = std::min(best, (0.93 - b) / 0.01);
      }
    }
    ASSERT_LT(best, 1e9);
    ASSERT_TRUE(r.resonance) << r.reason;
    EXPECT_NEAR(r.resonance->trips, best, 1e-9);
    EXPECT_NEAR(r.resonance->trips_sigma, 0, 1e-9);  // a perfect line has no scatter (rounding only)
    // 360 s per trip: hours = trips / 10.
    ASSERT_TRUE(r.resonance->hours);
    EXPECT_NEAR(*r.resonance->hours, best * 0.1, 1e-6);
    ASSERT_TRUE(r.limit);
    EXPECT_NEAR(r.limit->b, 1 - m.limit_pct / 100, 1e-12);
    EXPECT_NEAR(r.limit->trips, (0.93 - r.limit->b) / 0.01, 1e-9);
  }
}

TEST(Forecast, TheUncertaintyGrowsWithTheScatterAndTheDistance) {
  const ForecastModel m = paper_model();
  const RopeForecast tight = forecast({line(1, 1.0, -0.01, 10, {2}, 0.001)}, m, {}).ropes[0];
  const RopeForecast loose = forecast({line(1, 1.0, -0.01, 10, {2}, 0.003)}, m, {}).ropes[0];
  ASSERT_TRUE(tight.resonance && loose.resonance);
  EXPECT_GT(tight.resonance->trips_sigma, 0);
  // sigma_D is proportional to the residual sigma (the slope is the same: the pattern is
  // symmetric), so three times the scatter gives about three times the uncertainty.
  EXPECT_NEAR(loose.resonance->trips_sigma / tight.resonance->trips_sigma, 3.0, 0.3);
  // Farther targets are less certain: the limit (nearer) against the resonance.
  ASSERT_TRUE(tight.limit);
  EXPECT_LT(tight.limit->trips, tight.resonance->trips);
  EXPECT_LT(tight.limit->trips_sigma, tight.resonance->trips_sigma);
}

TEST(Forecast, IsNullWhenNotApproaching) {
  const ForecastModel m = paper_model();
  // Flat: no significant trend.
  RopeForecast flat = forecast({line(1, 1.0, 0.0, 10, {2}, 0.002)}, m, {}).ropes[0];
  EXPECT_FALSE(flat.resonance);
  EXPECT_FALSE(flat.limit);
  EXPECT_NE(flat.reason.find("no significant trend"), std::string::npos) << flat.reason;
  // Rising share of a rope whose f1 sits above 2 f_rot and below 3 f_rot: rising b moves f1
  // towards 3 f_rot (2.01 Hz) only far away (b near 1.9); the limit 1.1 comes first.
  RopeForecast up = forecast({line(1, 1.0, 0.01, 8, {2})}, m, {.horizon_trips = 50}).ropes[0];
  EXPECT_FALSE(up.resonance);
  ASSERT_TRUE(up.limit);
  EXPECT_NEAR(up.limit->b, 1.1, 1e-12);
  // No harmonic present: no resonance, the reason says so.
  RopeForecast bare = forecast({line(1, 1.0, -0.01, 8, {})}, m, {}).ropes[0];
  EXPECT_FALSE(bare.resonance);
  EXPECT_EQ(bare.reason, "no harmonic present at its sheave or the drum");
  // Too few trips.
  RopeForecast few = forecast({line(1, 1.0, -0.01, 3, {2})}, m, {}).ropes[0];
  EXPECT_FALSE(few.b_per_trip);
  EXPECT_EQ(few.reason, "too few trips (3 of 4)");
}

TEST(Forecast, OnlyTheNewestTripsOfTheWindowMakeTheTrend) {
  // Flat for 20 trips, then falling for the last 6: a window of 6 sees only the fall.
  RopeInput in = line(2, 1.0, 0.0, 20, {2});
  for (int i = 0; i < 6; ++i) in.points.push_back({21.0 + i, 1765660000.0 + 360.0 * i, 1.0 - 0.02 * (i + 1)});
  const RopeForecast r = forecast({in}, paper_model(), {.window_trips = 6}).ropes[0];
  EXPECT_EQ(r.trips_used, 6u);
  EXPECT_NEAR(*r.b_per_trip, -0.02, 1e-12);
  // Beyond the limit already: 0 trips to it.
  ASSERT_TRUE(r.limit);
  EXPECT_EQ(r.limit->trips, 0);
}

TEST(Forecast, AFullConveyanceHasItsOwnResonanceAndTheNearerOneWins) {
  ForecastModel m = paper_model();
  // Full: P_A = 129.5 kN + 19200 kg x 9.81 / 4 ropes (Eq. 3 at constant speed).
  m.points.push_back({"full", 129500 + 19200 * 9.81 / 4, 9.47});
  const RopeForecast r = forecast({line(3, 1.0, -0.01, 8, {2})}, m, {}).ropes[0];
  ASSERT_TRUE(r.resonance);
  // More tension raises f1: the b at which it meets 2 f_rot is lower when full, so the empty
  // conveyance's resonance is met first going down.
  EXPECT_NE(r.resonance->label.find("(empty)"), std::string::npos) << r.resonance->label;
  const double b_full = resonance_imbalance(1, 2 * f_rot(m), m.points[1].mean_tension_n, 9.47, 7.86, 43.74);
  EXPECT_LT(b_full, r.resonance->b);
}

TEST(Forecast, FitLineIsLeastSquares) {
  const LineFit f = fit_line({1, 2, 3, 4}, {2, 4, 5, 7});
  ASSERT_TRUE(f.ok);
  // Slope = Sxy/Sxx = 8.0/5 = 1.6; residuals -0.1, 0.3, -0.3, 0.1: sigma^2 = 0.2/2.
  EXPECT_NEAR(f.slope, 1.6, 1e-12);
  EXPECT_NEAR(f.residual_sigma, std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(f.slope_sigma, std::sqrt(0.1 / 5), 1e-12);
  EXPECT_FALSE(fit_line({1, 1, 1}, {1, 2, 3}).ok);
}

}  // namespace
}  // namespace catenary::history
