#include "catenary/daemon/service_clock.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace catenary::daemon {
namespace {

constexpr double kWall0 = 1765650000.0;
constexpr double kMono0 = 123.0;

TEST(ServiceClock, RunsOnTheMonotonicClockFromTheWallTimeAtStart) {
  ServiceClock c({kWall0, kMono0});
  EXPECT_DOUBLE_EQ(c.now_s(), kWall0);
  // Reading jitter between the two clocks (a few ms of preemption) is no step.
  for (int i = 1; i <= 1000; ++i) {
    const double jitter_s = 0.005 * std::sin(i);
    EXPECT_FALSE(c.observe({kWall0 + 0.1 * i + jitter_s, kMono0 + 0.1 * i}));
    EXPECT_NEAR(c.now_s(), kWall0 + 0.1 * i, 1e-6);
  }
  EXPECT_EQ(c.steps(), 0u);
  EXPECT_DOUBLE_EQ(c.wall_offset_s(), 0);
  EXPECT_DOUBLE_EQ(c.service_s(kMono0 + 7), kWall0 + 7);
}

TEST(ServiceClock, AStepIsReportedOnceAndShownTimesFollowIt) {
  for (const double step : {3600.0, -3600.0, 0.2, -0.2}) {
    SCOPED_TRACE(step);
    ServiceClock c({kWall0, kMono0});
    EXPECT_FALSE(c.observe({kWall0 + 1, kMono0 + 1}));
    const auto s = c.observe({kWall0 + 2 + step, kMono0 + 2});
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->size_s, step, 1e-6);
    EXPECT_EQ(s->forward(), step > 0);
    // Service time kept its pace; the wall clock is service time plus the step.
    EXPECT_NEAR(c.now_s(), kWall0 + 2, 1e-6);
    EXPECT_NEAR(c.to_wall_s(c.now_s()), kWall0 + 2 + step, 1e-6);
    for (int i = 3; i < 100; ++i) EXPECT_FALSE(c.observe({kWall0 + i + step, kMono0 + i}));
    EXPECT_EQ(c.steps(), 1u);
  }
}

TEST(ServiceClock, TheThresholdIsNtpsStepThreshold) {
  const double below = kClockStepThresholdS - 0.001, above = kClockStepThresholdS + 0.001;
  ServiceClock quiet({kWall0, kMono0});
  EXPECT_FALSE(quiet.observe({kWall0 + 1 + below, kMono0 + 1}));
  EXPECT_FALSE(quiet.observe({kWall0 + 2 - below, kMono0 + 2}));
  ServiceClock stepped({kWall0, kMono0});
  EXPECT_TRUE(stepped.observe({kWall0 + 1 + above, kMono0 + 1}));
  ServiceClock back({kWall0, kMono0});
  EXPECT_TRUE(back.observe({kWall0 + 1 - above, kMono0 + 1}));
}

TEST(ServiceClock, SmallStepsAddUpUntilTheyPassTheThreshold) {
  ServiceClock c({kWall0, kMono0});
  double wall = kWall0, mono = kMono0;
  std::vector<double> reported;
  for (int i = 0; i < 5; ++i) {
    wall += 1 + 0.05;  // 50 ms steps, each under the threshold
    mono += 1;
    if (auto s = c.observe({wall, mono})) reported.push_back(s->size_s);
  }
  // 0.05, 0.10, then 0.15 > 0.128: one step of the sum; then 0.05 and 0.10 again.
  ASSERT_EQ(reported.size(), 1u);
  EXPECT_NEAR(reported[0], 0.15, 1e-6);
  EXPECT_NEAR(c.to_wall_s(c.now_s()), wall - 0.10, 1e-6);
}

TEST(ServiceClock, AMonotonicReadingThatGoesBackIsNoElapsedTime) {
  ServiceClock c({kWall0, kMono0});
  EXPECT_FALSE(c.observe({kWall0 + 10, kMono0 + 10}));
  EXPECT_FALSE(c.observe({kWall0 + 10, kMono0 + 5}));
  EXPECT_NEAR(c.now_s(), kWall0 + 10, 1e-9);
}

}  // namespace
}  // namespace catenary::daemon
