#include "catenary/model/resonance_curve.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/tension.h"
#include "paper.h"
#include "second_hoist.h"

namespace catenary::model {
namespace {

constexpr double kTripTolerance = 0.02;  // fast against Newmark (fast_trip_test.cc)

CurveRequest paper_curve(std::vector<double> b) {
  CurveRequest r;
  r.hoist = testing::paper_hoist();
  r.trip = testing::paper_trip();
  r.drum = GrooveExcitation({{2, 0.18e-3, 0.0}});
  r.sheave = GrooveExcitation({{2, 4.53e-3, 0.0}});
  r.imbalances = std::move(b);
  return r;
}

TEST(ResonanceCurve, GridIsComputedAndIncludesItsEndOnTheGrid) {
  const auto g = imbalance_grid(0.8, 1.2, 0.1);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_DOUBLE_EQ(g.back(), 0.8 + 4 * 0.1);
  EXPECT_EQ(imbalance_grid(0.8, 1.25, 0.1).size(), 5u);  // 1.25 is off the grid
  EXPECT_EQ(imbalance_grid(0.8, 1.2, 0.0025).size(), 161u);
  EXPECT_TRUE(imbalance_grid(1.0, 0.9, 0.1).empty());
  EXPECT_TRUE(imbalance_grid(0.9, 1.0, 0).empty());
}

// Each point is the fast trip's maximum: within the fast trip's tolerance of the Newmark
// curve, f1 by the exact formula at cruise.
TEST(ResonanceCurve, MatchesTheNewmarkCurveAndTheExactF1) {
  CurveRequest fast = paper_curve(imbalance_grid(0.8, 1.2, 0.05));
  CurveRequest slow = fast;
  slow.evaluation = TripEvaluation::kNewmark;
  const ResonanceCurve a = resonance_curve(fast), b = resonance_curve(slow);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  ASSERT_EQ(a.points.size(), 9u);
  const double p_a = cruise_mean_tension_n(fast.hoist, fast.trip, 0);
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_NEAR(a.points[i].max_amplitude_m / b.points[i].max_amplitude_m, 1.0, kTripTolerance) << "b " << a.points[i].imbalance;
    EXPECT_NEAR(a.points[i].f1_hz, exact_natural_frequency_hz(1, a.points[i].imbalance * p_a, 9.47, 7.86, 43.74), 1e-12);
    if (i) {
      EXPECT_GT(a.points[i].f1_hz, a.points[i - 1].f1_hz);
    }
  }
}

// The curve peaks where f1 meets the sheave's 2nd harmonic (b = 0.845 by the exact formula):
// on a fine grid its largest point lies within 0.01 of it (a finite trip broadens and shifts
// the peak a little), and it stands above both ends of the band by a factor > 3.
TEST(ResonanceCurve, PeaksWhereF1MeetsTheSecondHarmonic) {
  const CurveRequest r = paper_curve(imbalance_grid(0.80, 0.90, 0.0025));
  const ResonanceCurve c = resonance_curve(r);
  ASSERT_TRUE(c.ok) << c.message;
  const auto top = std::max_element(c.points.begin(), c.points.end(),
                                    [](const auto& x, const auto& y) { return x.max_amplitude_m < y.max_amplitude_m; });
  const double f2 = 2 * rotation_frequency_hz(9.47, r.hoist.wheel_radius_m);
  const double b_res = tension_for_frequency_n(1, f2, 9.47, 7.86, 43.74) / cruise_mean_tension_n(r.hoist, r.trip, 0);
  EXPECT_NEAR(top->imbalance, b_res, 0.01);
  EXPECT_GT(top->max_amplitude_m, 3 * c.points.front().max_amplitude_m);
  EXPECT_GT(top->max_amplitude_m, 3 * c.points.back().max_amplitude_m);
}

// The second hoist resonates on the 1st harmonic (f1 = f_rot near b = 1.08).
TEST(ResonanceCurve, SecondHoistPeaksOnItsFirstHarmonic) {
  CurveRequest r;
  r.hoist = testing::second_hoist();
  r.trip = testing::second_trip();
  r.drum = testing::second_drum();
  r.sheave = testing::second_sheave();
  r.imbalances = imbalance_grid(0.95, 1.2, 0.005);
  const ResonanceCurve c = resonance_curve(r);
  ASSERT_TRUE(c.ok) << c.message;
  const auto top = std::max_element(c.points.begin(), c.points.end(),
                                    [](const auto& x, const auto& y) { return x.max_amplitude_m < y.max_amplitude_m; });
  const double f_rot = rotation_frequency_hz(12, 1.6);
  EXPECT_NEAR(top->f1_hz / f_rot, 1.0, 0.01);
}

TEST(ResonanceCurve, BadRequestsAreMessages) {
  EXPECT_FALSE(resonance_curve(paper_curve({})).ok);
  const ResonanceCurve c = resonance_curve(paper_curve({0.001}));
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.message.find("critical speed"), std::string::npos) << c.message;
}

}  // namespace
}  // namespace catenary::model
