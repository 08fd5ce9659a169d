#include "catenary/model/speed_envelope.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "catenary/model/band_samples.h"
#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/tension.h"
#include "paper.h"
#include "second_hoist.h"

namespace catenary::model {
namespace {

constexpr double kTripTolerance = 0.02;  // fast against Newmark (fast_trip_test.cc)

// The paper's fault case: ropes 2#-4# at b ~ 0.9 (section 4.1), the sheaves' 2nd harmonics
// of Table 2; 350 mm clear spacing, warnings at 50 % of it and at 150 mm.
EnvelopeRequest paper_envelope(double from, double to, double step) {
  EnvelopeRequest r;
  r.hoist = testing::paper_hoist();
  r.clear_spacing_m = 0.35;
  r.distance_m = 670;
  r.acceleration_m_per_s2 = 0.75;
  r.deceleration_m_per_s2 = 0.75;
  r.creep_speed_m_per_s = from;
  r.max_speed_m_per_s = to;
  r.speed_step_m_per_s = step;
  r.drum = GrooveExcitation({{2, 0.18e-3, 0.0}});
  const double sheave_mm[4] = {1.2, 2.0, 3.1, 4.53};
  const double band[4][2] = {{1.02, 1.10}, {0.88, 0.94}, {0.87, 0.93}, {0.86, 0.92}};
  for (int k = 0; k < 4; ++k)
    r.catenaries.push_back({k + 1, band[k][0], band[k][1], GrooveExcitation({{2, sheave_mm[k] * 1e-3, 0.0}})});
  r.collision_warning_fraction = 0.5;
  r.amplitude_warning_m = 0.15;
  r.band_points = 5;
  r.advisory_b_from = 0.8;
  r.advisory_b_to = 1.2;
  r.advisory_b_step = 0.02;
  return r;
}

// Each row's numbers are the worst fast trips over each band at that speed and load; the
// pairs are sums of neighbours; the safe speeds are exactly the speeds within limits for
// both loads; the advisory's b pass the limits they claim to.
TEST(SpeedEnvelope, RowsAreTheWorstTripsAndTheRangesFollowFromThem) {
  const EnvelopeRequest r = paper_envelope(6.5, 9.47, 1.0);
  const SpeedEnvelope e = speed_envelope(r);
  ASSERT_TRUE(e.ok) << e.message;
  ASSERT_EQ(e.speeds_m_per_s.size(), 4u);  // 6.5, 7.5, 8.5 and the maximum 9.47
  EXPECT_DOUBLE_EQ(e.speeds_m_per_s.back(), 9.47);
  ASSERT_EQ(e.rows.size(), 8u);
  // Catenary 4# at 8.5 m/s, full: recomputed on its own.
  const EnvelopeRow& row = e.rows[5];
  EXPECT_EQ(row.load, Load::kFull);
  const TripProfile trip{670, 8.5, 0.75, 0.75, TripDirection::kDescending};
  const double payload = r.hoist.payload_mass_kg;
  const auto samples = band_samples(r.hoist, trip, payload, 0.86, 0.92, 5, {2, 2});
  std::string error;
  const auto plan = TripPlan::make(r.hoist, trip, payload, r.drum, r.catenaries[3].sheave, {}, samples.front(),
                                   samples.back(), &error);
  ASSERT_TRUE(plan) << error;
  double worst = 0;
  for (double b : samples) worst = std::max(worst, plan->run(b).max_abs_displacement_m);
  EXPECT_NEAR(row.catenary_max_m[3] / worst, 1.0, 1e-6);  // tables differ by 1e-8
  for (size_t k = 0; k + 1 < 4; ++k)
    EXPECT_DOUBLE_EQ(row.pair_sum_m[k], row.catenary_max_m[k] + row.catenary_max_m[k + 1]);
  for (size_t i = 0; i < e.speeds_m_per_s.size(); ++i) {
    const bool safe = e.rows[2 * i].within_limits && e.rows[2 * i + 1].within_limits;
    bool listed = false;
    for (const auto& s : e.safe_speeds)
      listed |= e.speeds_m_per_s[i] >= s.from_m_per_s - 1e-12 && e.speeds_m_per_s[i] <= s.to_m_per_s + 1e-12;
    EXPECT_EQ(safe, listed) << e.speeds_m_per_s[i] << " m/s";
    for (const auto& rw : {e.rows[2 * i], e.rows[2 * i + 1]}) {
      bool within = true;
      for (double a : rw.catenary_max_m) within &= a < r.amplitude_warning_m;
      for (double s : rw.pair_sum_m) within &= s < 0.5 * 0.35;
      EXPECT_EQ(rw.within_limits, within);
    }
  }
  ASSERT_EQ(e.safe_imbalance.size(), 4u);
  EXPECT_GT(e.trips, 8 * 4 * 5);
}

// The excitation n c/(2 pi R) moves with the speed: a rope with a wide band is worst near the
// b at which f1 meets its 2nd harmonic at that speed, whatever the speed.
TEST(SpeedEnvelope, WorstImbalanceFollowsTheResonanceAcrossSpeeds) {
  EnvelopeRequest r = paper_envelope(7.0, 9.0, 1.0);
  r.catenaries.resize(1);
  // Wide enough to hold the resonance at 7-9 m/s, empty and full (b = 0.34..0.76).
  r.catenaries[0].imbalance_min = 0.3;
  r.catenaries[0].imbalance_max = 1.5;
  const SpeedEnvelope e = speed_envelope(r);
  ASSERT_TRUE(e.ok) << e.message;
  for (const EnvelopeRow& row : e.rows) {
    const TripProfile trip{670, row.speed_m_per_s, 0.75, 0.75, TripDirection::kDescending};
    const double payload = payload_kg(r.hoist, row.load);
    const double f1 = exact_natural_frequency_hz(1, row.worst_imbalance[0] * cruise_mean_tension_n(r.hoist, trip, payload),
                                                 row.speed_m_per_s, 7.86, 43.74);
    const double f2x = 2 * rotation_frequency_hz(row.speed_m_per_s, 2.25);
    EXPECT_NEAR(f1 / f2x, 1.0, 0.02) << row.speed_m_per_s << " m/s, load " << int(row.load);
  }
  EXPECT_LT(e.rows[0].worst_imbalance[0], e.rows[4].worst_imbalance[0]);  // slower: lower resonant b
}

// The same envelope by Newmark, on a small grid: within the fast trip's tolerance.
TEST(SpeedEnvelope, MatchesTheNewmarkEnvelope) {
  EnvelopeRequest r = paper_envelope(8.5, 9.47, 1.0);
  r.catenaries.resize(2);
  r.band_points = 3;
  r.advisory_b_from = 0.9;
  r.advisory_b_to = 0.9;
  EnvelopeRequest slow = r;
  slow.evaluation = TripEvaluation::kNewmark;
  const SpeedEnvelope a = speed_envelope(r), b = speed_envelope(slow);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i)
    for (size_t k = 0; k < 2; ++k)
      EXPECT_NEAR(a.rows[i].catenary_max_m[k] / b.rows[i].catenary_max_m[k], 1.0, kTripTolerance);
}

// Six ropes, their own spacing: five pairs per row.
TEST(SpeedEnvelope, SecondHoistHasFivePairs) {
  EnvelopeRequest r;
  r.hoist = testing::second_hoist();
  r.clear_spacing_m = 0.3;
  r.distance_m = 900;
  r.acceleration_m_per_s2 = 0.9;
  r.deceleration_m_per_s2 = 1.0;
  r.creep_speed_m_per_s = 10;
  r.max_speed_m_per_s = 12;
  r.speed_step_m_per_s = 1;
  r.drum = testing::second_drum();
  for (int k = 1; k <= 6; ++k) r.catenaries.push_back({k, 0.9 + 0.02 * k, 1.0 + 0.02 * k, testing::second_sheave()});
  r.amplitude_warning_m = 0.12;
  r.band_points = 3;
  r.advisory_b_step = 0.05;
  const SpeedEnvelope e = speed_envelope(r);
  ASSERT_TRUE(e.ok) << e.message;
  ASSERT_EQ(e.rows.size(), 6u);
  for (const auto& row : e.rows) {
    EXPECT_EQ(row.catenary_max_m.size(), 6u);
    EXPECT_EQ(row.pair_sum_m.size(), 5u);
  }
  EXPECT_EQ(e.safe_imbalance.size(), 6u);
}

TEST(SpeedEnvelope, BadRequestsAreMessages) {
  EnvelopeRequest r = paper_envelope(9, 8, 0.1);
  EXPECT_NE(speed_envelope(r).message.find("speed"), std::string::npos);
  r = paper_envelope(8, 9, 0.1);
  r.amplitude_warning_m = 0;
  EXPECT_NE(speed_envelope(r).message.find("amplitude warning"), std::string::npos);
  r = paper_envelope(8, 9, 0.1);
  r.catenaries.clear();
  EXPECT_FALSE(speed_envelope(r).ok);
}


// worst_first only reorders: the same values, and first the one at which f_1 at the
// cruise's middle meets the sheave's 2nd harmonic (the resonant b band_samples adds).
TEST(BandSamples, WorstFirstReordersTheResonanceFirst) {
  const HoistParameters h = testing::paper_hoist();
  const TripProfile trip{670, 9.47, 0.75, 0.75, TripDirection::kDescending};
  const std::vector<int> orders{2};
  const auto samples = band_samples(h, trip, 0, 0.8, 1.0, 7, orders);
  const auto ordered = worst_first(samples, h, trip, 0, orders);
  auto sorted = ordered;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, samples);
  const double f_ex = 2 * rotation_frequency_hz(9.47, h.wheel_radius_m);
  const double b_res = tension_for_frequency_n(1, f_ex, 9.47, h.main_rope_density_kg_per_m, h.catenary_length_m) /
                       cruise_mean_tension_n(h, trip, 0, 0.5);
  ASSERT_GT(b_res, 0.8);
  ASSERT_LT(b_res, 1.0);
  EXPECT_NEAR(ordered.front(), b_res, 1e-9);
}

}  // namespace
}  // namespace catenary::model
