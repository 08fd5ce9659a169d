#include "catenary/model/speed_profile.h"

#include <gtest/gtest.h>

#include "paper.h"

namespace catenary::model {
namespace {

TEST(SpeedProfile, PaperTripCoversItsDistanceInEightyThreeSeconds) {
  const TripProfile trip = testing::paper_trip();
  const SpeedProfile p = SpeedProfile::trapezoidal(trip);
  // t = v/a1 + v/a2 + (d - v^2/(2a1) - v^2/(2a2)) / v = 12.63 + 12.63 + 58.12 s.
  const double v = 9.47, a = 0.75;
  EXPECT_NEAR(p.duration_s(), 2 * v / a + (670 - v * v / a) / v, 1e-9);
  EXPECT_NEAR(p.at(p.end_s()).position_m, 670.0, 1e-9);
  EXPECT_NEAR(p.at(v / a / 2).speed_m_per_s, v / 2, 1e-12);
  EXPECT_NEAR(p.at(v / a / 2).accel_m_per_s2, a, 1e-12);
  EXPECT_NEAR(p.at(40).speed_m_per_s, v, 1e-12);
  const auto steady = p.longest_steady_interval();
  ASSERT_TRUE(steady);
  EXPECT_NEAR(steady->start_s, v / a, 1e-9);
  EXPECT_NEAR(steady->duration_s(), (670 - v * v / a) / v, 1e-9);
}

TEST(SpeedProfile, ShortTripBecomesTriangularAndAscendingIsNegative) {
  TripProfile trip{50, 9.47, 0.75, 0.75, TripDirection::kAscending};
  const SpeedProfile p = SpeedProfile::trapezoidal(trip);
  EXPECT_NEAR(p.at(p.end_s()).position_m, -50.0, 1e-9);
  EXPECT_NEAR(p.max_abs_speed_m_per_s(), std::sqrt(50 * 0.75), 1e-12);
  EXPECT_FALSE(p.longest_steady_interval());
}

TEST(SpeedProfile, SampledSeriesIsIntegratedExactlyAndBadSeriesAreRefused) {
  std::string error;
  const auto p = SpeedProfile::from_samples({0, 1, 3}, {0, 2, 2}, &error);
  ASSERT_TRUE(p) << error;
  EXPECT_NEAR(p->at(3).position_m, 1.0 + 4.0, 1e-12);
  EXPECT_FALSE(SpeedProfile::from_samples({0, 1, 1}, {0, 1, 2}, &error));
  EXPECT_NE(error.find("increase"), std::string::npos);
  EXPECT_FALSE(SpeedProfile::from_samples({0, NAN}, {0, 1}, &error));
  EXPECT_NE(error.find("finite"), std::string::npos);
  EXPECT_FALSE(SpeedProfile::from_samples({0}, {0}, &error));
}

}  // namespace
}  // namespace catenary::model
