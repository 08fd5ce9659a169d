#include "catenary/estimate/trip_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "catenary/model/speed_profile.h"
#include "synthetic.h"

namespace catenary::estimate {
namespace {

using model::TripDirection;
using model::TripProfile;

// Trips one after another, each after a rest: c(t) is the sum of the trapezoids shifted to
// their start (each is 0 outside its own duration).
struct TripRun {
  std::vector<double> start_s;  // start of each trip's motion
  std::vector<model::SpeedProfile> legs;
  double end_s = 0;
  double speed(double t) const {
    double c = 0;
    for (std::size_t i = 0; i < legs.size(); ++i) c += legs[i].at(t - start_s[i]).speed_m_per_s;
    return c;
  }
  double position(double t) const {  // depth: sum of each leg's travel so far
    double s = 0;
    for (std::size_t i = 0; i < legs.size(); ++i) s += legs[i].at(std::max(0.0, t - start_s[i])).position_m;
    return s;
  }
};

TripRun run_of(const std::vector<TripProfile>& trips, double rest_s) {
  TripRun r;
  double t = rest_s;
  for (const auto& trip : trips) {
    r.start_s.push_back(t);
    r.legs.push_back(model::SpeedProfile::trapezoidal(trip));
    t += r.legs.back().duration_s() + rest_s;
  }
  r.end_s = t;
  return r;
}

// Feeds the run's speed at rate_hz in 0.1 s blocks with N(0, sigma) noise, skipping blocks
// whose start lies in a gap [from, to).
void feed_speed(TripDetector& d, const TripRun& r, double rate_hz, double sigma, unsigned seed,
                std::vector<std::pair<double, double>> gaps = {}, double t_from = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const int per_block = int(std::lround(0.1 * rate_hz));
  for (int b = int(std::lround(t_from / 0.1)); b * 0.1 < r.end_s; ++b) {
    const double t0 = b * 0.1;
    bool skip = false;
    for (const auto& [from, to] : gaps) skip = skip || (t0 >= from && t0 < to);
    if (skip) continue;
    std::vector<double> c(static_cast<std::size_t>(per_block));
    for (int i = 0; i < per_block; ++i) c[std::size_t(i)] = r.speed(t0 + i / rate_hz) + noise(rng);
    ASSERT_TRUE(d.push_speed(t0, 1 / rate_hz, c).ok());
  }
}

struct Truth {
  double start_s, cruise_start_s, cruise_end_s, end_s, cruise_m_per_s, distance_m;
};
// The trapezoid's own corners: t1 = v / a1, cruise (D - v^2/2a1 - v^2/2a2) / v, t3 = t2 + v / a2.
Truth truth_of(const TripProfile& p, double start_s) {
  const double v = p.cruise_speed_m_per_s, a1 = p.acceleration_m_per_s2, a2 = p.deceleration_m_per_s2;
  const double t1 = v / a1, t2 = t1 + (p.distance_m - v * v / (2 * a1) - v * v / (2 * a2)) / v;
  return {start_s, start_s + t1, start_s + t2, start_s + t2 + v / a2, v, p.distance_m};
}

// Tolerances, from the sampling and the noise (sigma per sample at rate_hz, 0.1 s bins of
// sigma_bin = sigma / sqrt(samples per bin)); "5 se" is five standard errors, which 200
// seeds of every case below stay within (their worst draws reach 3.5 to 4):
//  - start/end: the last (first) sample at rest, |c| <= 0.05 m/s, lies after (before) the
//    true corner by at most (0.05 + 3 sigma)/a plus one sample interval (0.13 s at 0.75 m/s^2);
//  - ramps: the LS slope over the 20-80 % part (N bins over T = 0.6 v/a) has a standard
//    error sigma_bin / sqrt(N T^2 / 12): within max(1 %, 5 se);
//  - cruise corners: where the ramp line meets the median level; the line's error there,
//    extrapolated from the ramp's middle by v / 2a, is sigma_bin / sqrt(N) sqrt(1 +
//    12 (v / 2a / T)^2), over a in time: within max(0.05 s, 5 se);
//  - cruise speed: the median of hundreds of bins, 0.5 %;
//  - distance: the trapezoid integral is exact for piecewise-linear c but for the corners
//    between samples (a dt^2 / 8 each); the noise adds sigma dt sqrt(samples): max(0.1 %, 5 se).
void expect_trip(const Trip& got, const TripProfile& p, const Truth& want, double rate_hz, double sigma) {
  const double dt = 1 / rate_hz;
  EXPECT_GE(got.start_t_s, want.start_s - 1e-9);
  EXPECT_LE(got.start_t_s, want.start_s + (0.05 + 3 * sigma) / p.acceleration_m_per_s2 + dt);
  EXPECT_LE(got.end_t_s, want.end_s + 1e-9);
  EXPECT_GE(got.end_t_s, want.end_s - (0.05 + 3 * sigma) / p.deceleration_m_per_s2 - dt);
  const double sigma_bin = sigma / std::sqrt(std::max(1.0, 0.1 * rate_hz));
  const auto ramp_bins = [&](double a) { return 0.6 * want.cruise_m_per_s / a / 0.1; };
  const auto slope_tol = [&](double a) {
    const double ramp_s = 0.6 * want.cruise_m_per_s / a;
    return std::max(0.01 * a, 5 * sigma_bin / std::sqrt(ramp_bins(a) * ramp_s * ramp_s / 12));
  };
  const auto corner_tol = [&](double a) {
    const double ramp_s = 0.6 * want.cruise_m_per_s / a, lever = 0.5 * want.cruise_m_per_s / a / ramp_s;
    return std::max(0.05, 5 * sigma_bin / std::sqrt(ramp_bins(a)) * std::sqrt(1 + 12 * lever * lever) / a);
  };
  ASSERT_TRUE(got.reached_cruise());
  EXPECT_NEAR(*got.cruise_start_t_s, want.cruise_start_s, corner_tol(p.acceleration_m_per_s2));
  EXPECT_NEAR(*got.cruise_end_t_s, want.cruise_end_s, corner_tol(p.deceleration_m_per_s2));
  EXPECT_NEAR(got.cruise_speed_m_per_s, want.cruise_m_per_s, 0.005 * want.cruise_m_per_s);
  ASSERT_TRUE(got.accel_m_per_s2 && got.decel_m_per_s2);
  EXPECT_NEAR(*got.accel_m_per_s2, p.acceleration_m_per_s2, slope_tol(p.acceleration_m_per_s2));
  EXPECT_NEAR(*got.decel_m_per_s2, p.deceleration_m_per_s2, slope_tol(p.deceleration_m_per_s2));
  const double samples = (want.end_s - want.start_s) * rate_hz;
  EXPECT_NEAR(got.distance_m, want.distance_m, std::max(0.001 * want.distance_m, 5 * sigma * dt * std::sqrt(samples)));
  ASSERT_TRUE(got.direction);
  EXPECT_EQ(*got.direction, p.direction);
}

TEST(TripDetector, ThePapersTripComesBackCornerByCorner) {
  const TripProfile p = testing::paper_trip_profile();
  const TripRun r = run_of({p}, 5);
  TripDetector d;
  feed_speed(d, r, 50, 0.01, 1);
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  expect_trip(trips[0], p, truth_of(p, 5), 50, 0.01);
  EXPECT_EQ(trips[0].source, TripSource::kSpeed);
  EXPECT_FALSE(trips[0].degraded) << *trips[0].degraded;
  EXPECT_STREQ(direction_name(trips[0].direction), "down");
}

// Any hoist: a deep one (1200 m at 12 m/s, 1.0 and 0.8 m/s^2, ascending, speed at 10 Hz);
// men-riding at reduced speed (6.5 m/s, 0.5 m/s^2); inspection creep (0.5 m/s over 30 m at
// 0.2 m/s^2); a short trip at 2 m/s.
TEST(TripDetector, AnyHoistAndReducedSpeedsComeBack) {
  struct Case {
    TripProfile p;
    double rate_hz;
  };
  for (const Case& c : {Case{{1200, 12.0, 1.0, 0.8, TripDirection::kAscending}, 10},
                        Case{{670, 6.5, 0.5, 0.5, TripDirection::kDescending}, 50},
                        Case{{30, 0.5, 0.2, 0.2, TripDirection::kAscending}, 50},
                        Case{{60, 2.0, 0.4, 0.3, TripDirection::kDescending}, 20}}) {
    SCOPED_TRACE(c.p.cruise_speed_m_per_s);
    const TripRun r = run_of({c.p}, 4);
    TripDetector d;
    feed_speed(d, r, c.rate_hz, 0.01, 2);
    const auto trips = d.take_completed();
    ASSERT_EQ(trips.size(), 1u);
    expect_trip(trips[0], c.p, truth_of(c.p, 4), c.rate_hz, 0.01);
  }
}

// A trip too short to reach its cruise (40 m at 0.75 m/s^2 peaks at sqrt(a D) = 5.48 m/s):
// no cruise times, the peak as cruise speed (0.1 s bins cut a triangle's apex by a/4 bin =
// 0.02 m/s, the noise adds a few mm/s), the ramps still measured.
TEST(TripDetector, ATripThatNeverCruisesHasNoCruiseButItsRamps) {
  const TripProfile p{40, 9.47, 0.75, 0.75, TripDirection::kDescending};
  const TripRun r = run_of({p}, 4);
  TripDetector d;
  feed_speed(d, r, 50, 0.01, 3);
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  const Trip& t = trips[0];
  EXPECT_FALSE(t.reached_cruise());
  EXPECT_FALSE(t.cruise_end_t_s);
  EXPECT_NEAR(t.cruise_speed_m_per_s, std::sqrt(0.75 * 40), 0.05);
  ASSERT_TRUE(t.accel_m_per_s2 && t.decel_m_per_s2);
  EXPECT_NEAR(*t.accel_m_per_s2, 0.75, 0.0075);
  EXPECT_NEAR(*t.decel_m_per_s2, 0.75, 0.0075);
  EXPECT_NEAR(t.distance_m, 40, 0.04);
  // As a model profile it is the same triangle: D, v and the ramps give v^2/2a1 + v^2/2a2 = D.
  const auto conv = to_trip_profile(t, p);
  ASSERT_TRUE(conv.profile) << conv.reason;
  const auto back = model::SpeedProfile::trapezoidal(*conv.profile);
  EXPECT_NEAR(back.duration_s(), r.legs[0].duration_s(), 0.1);
  EXPECT_NEAR(back.max_abs_speed_m_per_s(), std::sqrt(0.75 * 40), 0.05);
}

// Down, dwell, up: two trips in order, each with its direction, and the live phase through
// the first one (the 1 s slope window lags the corners: checks keep 1.5 s clear of them).
TEST(TripDetector, SuccessiveTripsAndTheLivePhase) {
  TripProfile down = testing::paper_trip_profile(), up = down;
  up.direction = TripDirection::kAscending;
  const TripRun r = run_of({down, up}, 8);
  const Truth first = truth_of(down, 8);
  TripDetector d;
  struct Expect {
    double t_s;
    TripPhase phase;
  };
  const std::vector<Expect> checks{{4, TripPhase::kStopped},
                                   {first.start_s + 5, TripPhase::kAccelerating},
                                   {first.cruise_start_s + 1.5, TripPhase::kCruising},
                                   {first.cruise_end_s - 1.5, TripPhase::kCruising},
                                   {first.cruise_end_s + 1.5, TripPhase::kDecelerating},
                                   {first.end_s + 1.5, TripPhase::kStopped}};
  EXPECT_EQ(d.phase(0), TripPhase::kUnknown);
  double fed_to = 0;
  for (const Expect& e : checks) {
    // feed_speed goes by whole 0.1 s blocks from t_from.
    TripRun part = r;
    part.end_s = e.t_s;
    feed_speed(d, part, 50, 0.01, 4, {}, fed_to);
    fed_to = std::ceil(e.t_s / 0.1 - 1e-9) * 0.1;
    EXPECT_EQ(d.phase(e.t_s), e.phase) << "t " << e.t_s << ": " << to_string(d.phase(e.t_s));
  }
  ASSERT_TRUE(d.take_completed().size() == 1u);
  EXPECT_FALSE(d.current());
  feed_speed(d, r, 50, 0.01, 4, {}, fed_to);
  EXPECT_EQ(d.phase(r.end_s + 10), TripPhase::kUnknown);  // stale: nothing for 10 s
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  expect_trip(trips[0], up, truth_of(up, r.start_s[1]), 50, 0.01);
  EXPECT_STREQ(direction_name(trips[0].direction), "up");
}

// A 3 s gap in cruise is bridged (the trip is whole, distance exact: the bridge is linear
// at constant speed) and reported; a 25 s gap cuts the trip in two, both reported.
TEST(TripDetector, GapsAreBridgedOrCutTheTripAndSaySo) {
  const TripProfile p = testing::paper_trip_profile();
  const TripRun r = run_of({p}, 5);
  {
    TripDetector d;
    feed_speed(d, r, 50, 0.01, 5, {{40.0, 43.0}});
    const auto trips = d.take_completed();
    ASSERT_EQ(trips.size(), 1u);
    expect_trip(trips[0], p, truth_of(p, 5), 50, 0.01);
    ASSERT_TRUE(trips[0].degraded);
    EXPECT_NE(trips[0].degraded->find("gaps in the stream were bridged (longest 3.0 s)"), std::string::npos)
        << *trips[0].degraded;
  }
  {
    TripDetector d;
    feed_speed(d, r, 50, 0.01, 5, {{30.0, 55.0}});
    const auto trips = d.take_completed();
    ASSERT_EQ(trips.size(), 2u);
    ASSERT_TRUE(trips[0].degraded && trips[1].degraded);
    EXPECT_NE(trips[0].degraded->find("cut"), std::string::npos) << *trips[0].degraded;
    EXPECT_NE(trips[1].degraded->find("began before any sample at rest"), std::string::npos) << *trips[1].degraded;
    EXPECT_NEAR(trips[0].end_t_s, 29.98, 1e-9);
    EXPECT_NEAR(trips[1].start_t_s, 55.0, 1e-9);
    EXPECT_TRUE(trips[0].accel_m_per_s2 && !trips[0].decel_m_per_s2);
    EXPECT_TRUE(!trips[1].accel_m_per_s2 && trips[1].decel_m_per_s2);
  }
}

// Without a speed stream the position stream (20 Hz, 1 mm noise) gives the trip, its speed by
// differences over 0.2 s (noise 1 mm sqrt 2 / 0.2 s = 7 mm/s), its distance exactly.
TEST(TripDetector, ThePositionStreamAloneGivesTheTrip) {
  const TripProfile p{1200, 12.0, 1.0, 0.8, TripDirection::kDescending};
  const TripRun r = run_of({p}, 5);
  TripDetector d;
  std::mt19937 rng(6);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (int b = 0; b * 0.1 < r.end_s; ++b) {
    std::vector<double> s(2);
    for (int i = 0; i < 2; ++i) s[std::size_t(i)] = 100 + r.position(b * 0.1 + i * 0.05) + noise(rng);
    ASSERT_TRUE(d.push_position(b * 0.1, 0.05, s).ok());
  }
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  const Trip& t = trips[0];
  EXPECT_EQ(t.source, TripSource::kPosition);
  EXPECT_TRUE(t.distance_from_position);
  EXPECT_NEAR(t.distance_m, 1200, 0.005);
  const Truth want = truth_of(p, 5);
  ASSERT_TRUE(t.reached_cruise());
  EXPECT_NEAR(t.cruise_speed_m_per_s, 12.0, 0.01);
  EXPECT_NEAR(*t.cruise_start_t_s, want.cruise_start_s, 0.1);
  EXPECT_NEAR(*t.cruise_end_t_s, want.cruise_end_s, 0.1);
  EXPECT_NEAR(*t.accel_m_per_s2, 1.0, 0.02);
  EXPECT_NEAR(*t.decel_m_per_s2, 0.8, 0.02);
  EXPECT_EQ(*t.direction, TripDirection::kDescending);
}

// Jerk-limited ramps (the corners rounded over 2 s, as real winders drive): the fitted ramp
// is the constant acceleration between the roundings, the cruise level and distance hold.
TEST(TripDetector, RoundedCornersKeepTheRampsAcceleration) {
  // c(t) with 2 s parabolic blends at each corner of a 0.75 m/s^2 trapezoid, sampled finely.
  const double a = 0.75, v = 9.47, blend = 2.0, cruise_s = 50;
  std::vector<double> ts, cs;
  const double t_ramp = v / a + blend;  // ramp time including the two half-blends
  auto ramp = [&](double x) {           // speed at x into a rounded ramp from 0 to v
    const double j = a / blend;
    if (x <= 0) return 0.0;
    if (x < blend) return 0.5 * j * x * x;
    if (x < t_ramp - blend) return 0.5 * j * blend * blend + a * (x - blend);
    if (x < t_ramp) return v - 0.5 * j * (t_ramp - x) * (t_ramp - x);
    return v;
  };
  const double rest = 5, t2 = rest + t_ramp + cruise_s, end = t2 + t_ramp;
  for (double t = 0; t <= end + 5; t += 0.01) {
    ts.push_back(t);
    cs.push_back(t < t2 ? ramp(t - rest) : ramp(end - t));
  }
  std::string error;
  const auto profile = model::SpeedProfile::from_samples(ts, cs, &error);
  ASSERT_TRUE(profile) << error;
  TripDetector d;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  double distance = 0;
  for (int b = 0; b * 0.1 < end + 5; ++b) {
    std::vector<double> c(5);
    for (int i = 0; i < 5; ++i) c[std::size_t(i)] = profile->at(b * 0.1 + i * 0.02).speed_m_per_s + noise(rng);
    d.push_speed(b * 0.1, 0.02, c);
  }
  distance = profile->at(end + 5).position_m;
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  const Trip& t = trips[0];
  ASSERT_TRUE(t.reached_cruise() && t.accel_m_per_s2 && t.decel_m_per_s2);
  // The 20-80 % window (1.9 .. 7.6 m/s) lies within the linear part (0.75 .. 8.72 m/s).
  EXPECT_NEAR(*t.accel_m_per_s2, a, 0.01 * a);
  EXPECT_NEAR(*t.decel_m_per_s2, a, 0.01 * a);
  EXPECT_NEAR(t.cruise_speed_m_per_s, v, 0.005 * v);
  EXPECT_NEAR(t.distance_m / distance, 1.0, 0.001);
  // The equivalent corners: the linear part extended to v, one half-blend in from the ends.
  EXPECT_NEAR(*t.cruise_start_t_s, rest + blend / 2 + v / a, 0.05);
  EXPECT_NEAR(*t.cruise_end_t_s, end - blend / 2 - v / a, 0.05);
}

// A trip longer than max_bins bins is kept at a coarser resolution: still measured.
TEST(TripDetector, ALongTripHalvesItsResolutionAndStaysMeasured) {
  const TripProfile p{3000, 1.5, 0.3, 0.3, TripDirection::kDescending};  // ~2000 s of creep
  const TripRun r = run_of({p}, 5);
  TripDetectorOptions o;
  o.max_bins = 4096;  // 20000 bins of 0.1 s needed: halved 3 times, to 0.8 s
  TripDetector d(o);
  feed_speed(d, r, 10, 0.01, 8);
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  const Truth want = truth_of(p, 5);
  ASSERT_TRUE(trips[0].reached_cruise());
  EXPECT_NEAR(trips[0].cruise_speed_m_per_s, 1.5, 0.0075);
  EXPECT_NEAR(trips[0].distance_m / 3000, 1.0, 0.001);
  // The 5 s ramps in 0.8 s bins: their 20-80 % parts hold 3 or 4 bins, still a line (a
  // bin's mean time and speed lie on the ramp), with sigma = 0.01 m/s per bin of 8 samples.
  ASSERT_TRUE(trips[0].accel_m_per_s2 && trips[0].decel_m_per_s2);
  EXPECT_NEAR(*trips[0].accel_m_per_s2, 0.3, 0.015);
  EXPECT_NEAR(*trips[0].decel_m_per_s2, 0.3, 0.015);
  EXPECT_NEAR(*trips[0].cruise_start_t_s, want.cruise_start_s, 0.3);
  EXPECT_NEAR(*trips[0].cruise_end_t_s, want.cruise_end_s, 0.3);
}

TEST(TripDetector, ATripBecomesTheModelsProfile) {
  const TripProfile p{1200, 12.0, 1.0, 0.8, TripDirection::kAscending};
  const TripRun r = run_of({p}, 5);
  TripDetector d;
  feed_speed(d, r, 50, 0.01, 9);
  const auto trips = d.take_completed();
  ASSERT_EQ(trips.size(), 1u);
  const auto conv = to_trip_profile(trips[0], testing::paper_trip_profile());
  ASSERT_TRUE(conv.profile) << conv.reason;
  EXPECT_TRUE(conv.defaulted.empty());
  EXPECT_EQ(conv.profile->direction, TripDirection::kAscending);
  const auto back = model::SpeedProfile::trapezoidal(*conv.profile);
  EXPECT_NEAR(back.duration_s(), r.legs[0].duration_s(), 0.1);
  EXPECT_NEAR(std::abs(back.at(back.end_s()).position_m), 1200, 1.2);
  // Direction unknown (the fallback's trips): taken from the fallback profile, and said so.
  Trip blind = trips[0];
  blind.direction.reset();
  blind.decel_m_per_s2.reset();
  const auto defaulted = to_trip_profile(blind, testing::paper_trip_profile());
  ASSERT_TRUE(defaulted.profile);
  EXPECT_EQ(defaulted.profile->direction, TripDirection::kDescending);
  EXPECT_EQ(defaulted.profile->deceleration_m_per_s2, 0.75);
  EXPECT_EQ(defaulted.defaulted, (std::vector<std::string>{"deceleration_m_per_s2", "direction"}));
  Trip none;
  EXPECT_FALSE(to_trip_profile(none, testing::paper_trip_profile()).profile);
}

TEST(TripDetector, BadInputIsRefusedWithAReason) {
  TripDetector d;
  const std::vector<double> c{1.0, NAN, 1.0};
  PushResult r = d.push_speed(0, 0.02, c);
  EXPECT_EQ(r.refused, 1u);
  r = d.push_speed(10, 1e-5, c);
  EXPECT_EQ(r.refused, 3u);
  EXPECT_NE(r.reason.find("maximum"), std::string::npos);
  EXPECT_FALSE(TripDetectorOptions{}.problem());
  EXPECT_TRUE(TripDetectorOptions{.ramp_low = 0.9}.problem());
  EXPECT_TRUE(TripDetectorOptions{.max_gap_s = 20}.problem());
}

}  // namespace
}  // namespace catenary::estimate
