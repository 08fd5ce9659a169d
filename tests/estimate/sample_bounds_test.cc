// Every window is bounded in samples as well as in time, and a block far from its stream's
// rate is refused with a reason the caller can count.
#include <gtest/gtest.h>

#include <vector>

#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/sample_window.h"
#include "catenary/estimate/tension_estimator.h"
#include "synthetic.h"

namespace catenary::estimate {
namespace {

TEST(SampleBounds, TheDerivedBoundIsTheSpanAtTheFastestRate) {
  EXPECT_EQ(SampleWindow(20, {100, 2000}).max_samples(), 40001u);
  EXPECT_EQ(SampleWindow(20, {100, 2000}, 500).max_samples(), 500u);
  EXPECT_EQ((RateLimits{0, 50}.max_samples(2.0)), 101u);
  EXPECT_FALSE(kDeflectionRates.problem());
  EXPECT_TRUE((RateLimits{0, 0}.problem()));
  EXPECT_TRUE((RateLimits{10, 5}.problem()));
}

// A configured bound below the rate's: the window holds that many, the newest.
TEST(SampleBounds, AWindowNeverHoldsMoreThanItsBound) {
  SampleWindow w(20, {100, 2000}, 1000);
  std::vector<double> v(5000, 1.0);
  const PushResult r = w.push(100.0, 1 / 2000.0, v);
  EXPECT_EQ(r.accepted, 5000u);
  EXPECT_EQ(w.samples().size(), 1000u);
  EXPECT_DOUBLE_EQ(w.samples().back().t_s, 100.0 + 4999 / 2000.0);
}

// dt = 1 us (a gateway sending milliseconds as seconds' thousandths, say): refused whole, the
// reason names the rate and the limit; so is a block at 10 Hz on a 100-2000 Hz stream.
// Single samples closer than half the fastest interval are refused one by one.
TEST(SampleBounds, ABlockFarFromTheStreamsRateIsRefusedWithAReason) {
  SampleWindow w(20, {100, 2000});
  const std::vector<double> v(100, 0.5);
  PushResult r = w.push(10.0, 1e-6, v);
  EXPECT_EQ(r.refused, 100u);
  EXPECT_EQ(r.accepted, 0u);
  EXPECT_NE(r.reason.find("above this stream's maximum 2000 Hz"), std::string::npos) << r.reason;
  r = w.push(10.0, 0.1, v);
  EXPECT_EQ(r.refused, 100u);
  EXPECT_NE(r.reason.find("below this stream's minimum 100 Hz"), std::string::npos) << r.reason;
  EXPECT_TRUE(w.samples().empty());
  ASSERT_TRUE(w.push(10.0, 0.5).ok());
  r = w.push(10.0001, 0.5);  // 0.1 ms < 0.25 ms
  EXPECT_EQ(r.refused, 1u);
  EXPECT_NE(r.reason.find("less than half"), std::string::npos) << r.reason;
  EXPECT_TRUE(w.push(10.002, 0.5).ok());
}

TEST(SampleBounds, TheHarmonicEstimatorRefusesOffRateBlocks) {
  HarmonicEstimator groove;
  const std::vector<double> v(50, 1.0);
  EXPECT_EQ(groove.push(0.0, 1e-5, v).refused, 50u);
  EXPECT_EQ(groove.push(0.0, 0.002, v).accepted, 50u);
  EXPECT_FALSE((HarmonicOptions{.rate = {0, 0}}.problems().empty()));
  EXPECT_FALSE((HarmonicOptions{.max_samples = 10}.problems().empty()));
  // window_s + chunk_s at 2000 Hz.
  EXPECT_EQ(groove.window().max_samples(), 42001u);
}

TEST(SampleBounds, TheTrackersHistoryIsBoundedInKnotsAndRefusesOffRateBlocks) {
  RotationTrackerOptions o = testing::paper_tracker().options();
  o.max_knots = 100;
  RotationTracker r(o);
  const std::vector<double> c(1000, 9.47);
  EXPECT_EQ(r.push_speed(0, 0.02, c).accepted, 1000u);  // 20 s at 50 Hz
  EXPECT_FALSE(r.angle_rad(10.0));                       // beyond the last 100 knots
  ASSERT_TRUE(r.angle_rad(19.0));
  EXPECT_NEAR(*r.angle_rad(19.0) * testing::kPaperRadiusM, 9.47 * 19.0, 1e-9);
  EXPECT_DOUBLE_EQ(*r.continuous_since_s(), 0.0);
  const PushResult bad = r.push_speed(30, 1e-4, c);
  EXPECT_EQ(bad.refused, 1000u);
  EXPECT_NE(bad.reason.find("maximum"), std::string::npos);
  EXPECT_FALSE((RotationTrackerOptions{.wheel_radius_m = 2, .rate = {5, 1}}.problems().empty()));
}

TEST(SampleBounds, TheTensionBandIsBoundedAndOffRateBlocksAreRefused) {
  TensionOptions o;
  o.cylinders.assign(2, {0.0201, 0.0});
  o.band_record_interval_s = 0;  // an entry per sample: bounded by the rate
  o.band_window_s = 10;
  o.max_band_entries = 50;
  TensionEstimator est(o);
  const std::vector<double> p(500, 6.4);
  EXPECT_EQ(est.push_pressure(0, 0, 0.01, p).accepted, 500u);
  EXPECT_EQ(est.push_pressure(1, 0.005, 0.01, p).accepted, 500u);
  const TensionEstimate e = est.estimate();
  ASSERT_TRUE(e.valid) << e.reason;
  // Cylinder 1's samples (0.01 s apart, after all of cylinder 0's) record the entries: the
  // newest 50 of them cover 49 intervals.
  EXPECT_NEAR(e.band_covered_s, 49 * 0.01, 1e-9);
  const PushResult bad = est.push_pressure(0, 100, 1e-4, p);
  EXPECT_EQ(bad.refused, 500u);
  EXPECT_NE(bad.reason.find("1/dt"), std::string::npos) << bad.reason;
}

TEST(SampleBounds, TheEndStopWindowIsBoundedAndTooFrequentSnapshotsAreRefused) {
  EndStopDetector d(3, {.window_s = 100, .max_snapshot_hz = 10, .max_snapshots = 60});
  const std::vector<double> p{6.4, 6.4, 6.4};
  for (int i = 0; i < 200; ++i) ASSERT_FALSE(d.push(i * 0.1, p));
  EXPECT_EQ(d.evaluate().sample_count, 60u);
  const auto refused = d.push(19.92, p);  // 0.02 s after the last, < 0.05 s
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("max_snapshot_hz"), std::string::npos);
  EXPECT_FALSE((EndStopOptions{.max_snapshots = 10}.problems().empty()));
}

}  // namespace
}  // namespace catenary::estimate
