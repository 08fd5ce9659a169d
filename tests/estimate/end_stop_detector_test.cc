#include "catenary/estimate/end_stop_detector.h"

#include <gtest/gtest.h>

#include "trip_pressures.h"

namespace catenary::estimate {
namespace {

// The paper's imbalance (section 4.1): a large but fixed imbalance is not an end stop.
const std::vector<double> kImbalance{1.31, 0.89, 0.91, 0.89};
constexpr double kNoiseMpa = 0.01;  // 0.15 % of 6.4 MPa
constexpr double kTripEndS = 83;    // the paper's trip lasts 83.4 s

EqualisationEstimate run(const testing::PressureSeries& s, EndStopOptions o = {.window_s = 90}) {
  EndStopDetector d(4, o);
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    const auto bad = d.push(s.t_s[i], s.p_mpa[i]);
    EXPECT_FALSE(bad) << *bad;
  }
  return d.evaluate();
}

// All equalising: the common movement over the trip is the +-7.6 % of the ramps (a/g). The
// elasticities are 1 up to the noise (0.01 MPa against a detrended movement of ~0.2 MPa:
// a few %); the 0.5 threshold is far from both 1 and the stuck case's 0.
TEST(EndStopDetector, EqualisingCylindersWithAFixedImbalanceAreNotFlagged) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    for (const auto& b : {std::vector<double>{1, 1, 1, 1}, kImbalance}) {
      const auto r = run(testing::trip_pressures(b, kTripEndS, 10, kNoiseMpa, seed));
      ASSERT_TRUE(r.valid) << r.reason;
      for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_TRUE(r.cylinders[k].decidable);
        EXPECT_FALSE(r.cylinders[k].stopped_equalising) << "cylinder " << k + 1;
        EXPECT_NEAR(r.cylinders[k].elasticity, 1.0, 0.1) << "cylinder " << k + 1;
        EXPECT_GT(r.cylinders[k].correlation, 0.9);
      }
    }
  }
}

// Piston 4 on its stop, its pressure held at 5.8 MPa: it alone is flagged, although its
// neighbours' references (the mean of the others) include it until it is excluded.
TEST(EndStopDetector, APistonHeldAtItsStopIsFlaggedAndTheOthersAreNot) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const auto r = run(testing::trip_pressures(
        kImbalance, kTripEndS, 10, kNoiseMpa, seed,
        0, [](std::size_t k, double) { return k == 3 ? std::optional(5.8) : std::nullopt; }));
    ASSERT_TRUE(r.valid) << r.reason;
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_EQ(r.cylinders[k].stopped_equalising, k == 3) << "cylinder " << k + 1 << " seed " << seed;
    EXPECT_LT(std::abs(r.cylinders[3].elasticity), 0.2);
    // Its share drifts with the others' common movement: about the ramps' 15 %.
    EXPECT_GT(r.cylinders[3].share_max - r.cylinders[3].share_min, 0.1);
  }
}

// Piston 2 on its stop with a pressure drifting on its own (5.5 -> 6.2 MPa over the trip,
// a slow leak or warming): the linear detrending keeps the drift from looking like following.
TEST(EndStopDetector, ADriftingStuckPistonIsFlagged) {
  const auto r = run(testing::trip_pressures(
      kImbalance, kTripEndS, 10, kNoiseMpa, 4, 0,
      [](std::size_t k, double t) { return k == 1 ? std::optional(5.5 + 0.7 * t / kTripEndS) : std::nullopt; }));
  ASSERT_TRUE(r.valid) << r.reason;
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(r.cylinders[k].stopped_equalising, k == 1) << k + 1;
}

// At cruise the tension hardly moves (tail ropes balance the main ropes): nothing to tell
// an equalising cylinder from a stuck one, so nothing is decided and nothing flagged.
TEST(EndStopDetector, CruiseAloneIsNotDecidable) {
  auto s = testing::trip_pressures(kImbalance, 65, 10, kNoiseMpa, 2, 0,
                                   [](std::size_t k, double) { return k == 3 ? std::optional(5.8) : std::nullopt; });
  EndStopDetector d(4, {.window_s = 40});
  for (std::size_t i = 0; i < s.t_s.size(); ++i) d.push(s.t_s[i], s.p_mpa[i]);
  const auto r = d.evaluate();
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("not decidable"), std::string::npos);
  for (const auto& c : r.cylinders) EXPECT_FALSE(c.stopped_equalising);
}

TEST(EndStopDetector, BadSnapshotsAreRefusedWithAReason) {
  EndStopDetector d(4);
  const std::vector<double> ok{6.4, 6.4, 6.4, 6.4}, nan{6.4, NAN, 6.4, 6.4}, three{6.4, 6.4, 6.4};
  EXPECT_FALSE(d.push(0, ok));
  EXPECT_TRUE(d.push(0, ok));  // time does not increase
  EXPECT_TRUE(d.push(1, nan));
  EXPECT_TRUE(d.push(2, three));
  EXPECT_FALSE(d.evaluate().valid);
  EXPECT_TRUE(EndStopOptions{}.problems().empty());
  EXPECT_FALSE(EndStopOptions{.window_s = -1}.problems().empty());
}

}  // namespace
}  // namespace catenary::estimate
