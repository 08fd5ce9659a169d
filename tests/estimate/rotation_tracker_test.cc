#include "catenary/estimate/rotation_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "catenary/model/speed_profile.h"
#include "synthetic.h"

namespace catenary::estimate {
namespace {

using testing::kPaperRadiusM;

// Pushes the profile's speed at 50 Hz over [t0, t1] and returns the last time pushed.
void push_speed(RotationTracker& r, const model::SpeedProfile& p, double t0, double t1) {
  std::vector<double> c;
  for (double t = t0; t <= t1 + 1e-9; t += 0.02) c.push_back(p.at(t).speed_m_per_s);
  r.push_speed(t0, 0.02, c);
}

// Trapezoid integration of piecewise-linear c is exact, and the interpolation between
// samples is the matching quadratic: theta = s(t)/R to rounding when the profile's knees
// fall on samples.
TEST(RotationTracker, AngleOfAPiecewiseLinearSpeedIsExact) {
  std::string error;
  const auto profile = model::SpeedProfile::from_samples({0, 10, 40, 50}, {0, 7.5, 7.5, 0}, &error);
  ASSERT_TRUE(profile) << error;
  auto r = testing::paper_tracker();
  push_speed(r, *profile, 0, 52);
  for (double t : {0.013, 5.0, 10.0, 27.321, 45.5, 51.99}) {
    const auto theta = r.angle_rad(t);
    ASSERT_TRUE(theta) << t;
    EXPECT_NEAR(*theta * kPaperRadiusM, profile->at(t).position_m, 1e-9) << t;
  }
}

// Along the paper's trip the knees (12.63 s, 70.7 s, 83.3 s) fall between the 50 Hz samples:
// each costs at most a dt^2 / 8 = 3.75e-5 m of position (the corner cut by the chord).
TEST(RotationTracker, AngleFollowsThePaperTripWithinTheSamplingOfItsKnees) {
  const auto profile = model::SpeedProfile::trapezoidal(testing::paper_trip_profile());
  auto r = testing::paper_tracker();
  push_speed(r, profile, 0, 90);
  const double per_knee_m = 0.75 * 0.02 * 0.02 / 8;
  for (double t : {0.013, 5.0, 12.627, 40.0, 75.31, 83.0, 89.99}) {
    const auto theta = r.angle_rad(t);
    ASSERT_TRUE(theta) << t;
    const int knees = (t > 12.62) + (t > 70.7) + (t > 83.3);
    EXPECT_NEAR(*theta * kPaperRadiusM, profile.at(t).position_m, knees * per_knee_m + 1e-9) << t;
  }
  EXPECT_FALSE(r.angle_rad(90.5));  // after the newest sample: not known yet
  EXPECT_FALSE(r.angle_rad(-1));
}

TEST(RotationTracker, OperatingStatesFollowTheTripWithTheRotationFrequency) {
  const auto profile = model::SpeedProfile::trapezoidal(testing::paper_trip_profile());
  auto r = testing::paper_tracker();
  struct Expect {
    double t_s;
    OperatingState state;
  };
  // Ramps of 12.63 s at 0.75 m/s^2; cruise 12.63 .. 70.7 s; at rest from 83.3 s. The 1 s
  // smoothing of dc/dt lags the knees by up to 1 s, so the checks keep clear of them.
  for (Expect e : {Expect{0.0, OperatingState::kStopped}, {5, OperatingState::kAccelerating},
                   {40, OperatingState::kSteady}, {76, OperatingState::kDecelerating},
                   {86, OperatingState::kStopped}}) {
    push_speed(r, profile, r.state().valid ? r.state().t_s + 0.02 : 0.0, e.t_s);
    EXPECT_EQ(r.state().state, e.state) << "t = " << e.t_s << ": " << to_string(r.state().state);
  }
  push_speed(r, profile, 86.02, 88);
  auto cruise = testing::paper_tracker();
  push_speed(cruise, profile, 30, 40);
  EXPECT_NEAR(cruise.state().rotation_hz, 9.47 / (2 * std::numbers::pi * kPaperRadiusM), 1e-12);
  EXPECT_NEAR(cruise.state().accel_m_per_s2, 0.0, 1e-9);
  EXPECT_EQ(cruise.state().source, RotationSource::kSpeed);
}

// The ascending side runs at c < 0: accelerating still means |c| growing.
TEST(RotationTracker, AscendingTripAcceleratesWithNegativeSpeed) {
  model::TripProfile trip = testing::paper_trip_profile();
  trip.direction = model::TripDirection::kAscending;
  const auto profile = model::SpeedProfile::trapezoidal(trip);
  auto r = testing::paper_tracker();
  push_speed(r, profile, 0, 5);
  EXPECT_LT(r.state().speed_m_per_s, 0);
  EXPECT_EQ(r.state().state, OperatingState::kAccelerating);
  EXPECT_NEAR(r.state().accel_m_per_s2, -0.75, 1e-9);
}

TEST(RotationTracker, AGapBreaksTheAngleAndStartsANewStretch) {
  auto r = testing::paper_tracker();
  const std::vector<double> c(50, 9.47);
  r.push_speed(0, 0.02, c);
  r.push_speed(5, 0.02, c);  // 4 s of silence > max_gap_s = 1 s
  EXPECT_FALSE(r.angle_rad(0.5));
  EXPECT_FALSE(r.angle_rad(3.0));
  ASSERT_TRUE(r.continuous_since_s());
  EXPECT_DOUBLE_EQ(*r.continuous_since_s(), 5.0);
  ASSERT_TRUE(r.angle_rad(5.5));
}

// The stretch's start stays put while old angles leave the history (a caller keeps its sums
// across publishes only while it does), and angles older than the history are not given.
TEST(RotationTracker, TheStretchOutlivesItsHistory) {
  RotationTrackerOptions o = testing::paper_tracker().options();
  o.history_s = 10;
  RotationTracker r(o);
  const std::vector<double> c(50, 9.47);
  for (int s = 0; s < 30; ++s) r.push_speed(s + (s ? 0.02 : 0.0), 0.02, std::span(c).subspan(s ? 1 : 0));
  ASSERT_TRUE(r.continuous_since_s());
  EXPECT_DOUBLE_EQ(*r.continuous_since_s(), 0.0);
  EXPECT_FALSE(r.angle_rad(5.0));
  ASSERT_TRUE(r.angle_rad(25.0));
  EXPECT_NEAR(*r.angle_rad(25.0) * kPaperRadiusM, 9.47 * 25.0, 1e-9);
}

// The slope sums slide (the newest knot added, the expired subtracted, re-summed every 64
// knots around a new origin): over 2000 s of a noisy speed with a gap, dc/dt stays the least-
// squares slope of the last accel_window_s of knots computed directly. 1e-9 m/s^2: the
// direct fit's own rounding at |c| ~ 10 m/s over 50 knots is ~1e-13.
TEST(RotationTracker, SlidingSlopeEqualsTheDirectFit) {
  auto r = testing::paper_tracker();
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> ts, cs;
  double t = 0;
  for (int i = 0; i < 100000; ++i) {
    t += (i == 40000) ? 3.0 : 0.02;  // one gap longer than max_gap_s
    const double c = 8 * std::sin(t / 30) + noise(rng);
    r.push_speed(t, 0.0, std::span(&c, 1));
    if (i == 40000) ts.clear(), cs.clear();
    ts.push_back(t), cs.push_back(c);
    if (i % 997 != 0) continue;
    double n = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
    for (std::size_t k = ts.size(); k-- > 0 && ts[k] >= t - 1.0;) {
      const double x = ts[k] - t;
      n += 1, sx += x, sxx += x * x, sy += cs[k], sxy += x * cs[k];
    }
    const double direct = n >= 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : 0.0;
    ASSERT_NEAR(r.state().accel_m_per_s2, direct, 1e-9) << "t " << t;
  }
}

TEST(RotationTracker, PositionStreamGivesAngleAndSpeedWhenThereIsNoSpeedStream) {
  auto r = testing::paper_tracker();
  std::vector<double> s;
  for (int i = 0; i < 500; ++i) s.push_back(100.0 + 9.47 * i * 0.02);
  r.push_position(0, 0.02, s);
  EXPECT_EQ(r.state().source, RotationSource::kPosition);
  EXPECT_NEAR(r.state().speed_m_per_s, 9.47, 1e-9);
  EXPECT_NEAR(*r.angle_rad(3.01) * kPaperRadiusM, 100 + 9.47 * 3.01, 1e-9);
  EXPECT_EQ(r.state().state, OperatingState::kSteady);
}

TEST(RotationTracker, BadSamplesAndOptionsAreRefused) {
  auto r = testing::paper_tracker();
  const std::vector<double> c{1.0, NAN, 1.0};
  const PushResult pr = r.push_speed(0, 0.02, c);
  EXPECT_EQ(pr.accepted, 2u);
  EXPECT_EQ(pr.refused, 1u);
  EXPECT_EQ(r.push_speed(0.0, 0.02, c).accepted, 0u);  // not after the newest sample
  EXPECT_FALSE(RotationTrackerOptions{}.problems().empty());     // radius 0
  EXPECT_TRUE(testing::paper_tracker().options().problems().empty());
}

}  // namespace
}  // namespace catenary::estimate
