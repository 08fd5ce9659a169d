#include "catenary/ingest/health.h"
#include "catenary/ingest/ingestor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace catenary::ingest {
namespace {

constexpr ChannelId kSpeed{ChannelKind::kWinderSpeed, 0};
constexpr ChannelId kSheave4{ChannelKind::kSheaveDeflection, 4};
constexpr ChannelId kCylinder2{ChannelKind::kEqualizerPressure, 2};

SampleBlock one(double t, std::optional<double> v, std::optional<uint64_t> seq = std::nullopt) {
  SampleBlock b;
  b.t0_s = t;
  b.values = {v};
  b.seq = seq;
  return b;
}

const KindHealthOptions& opts(ChannelKind k) {
  static const HealthOptions h = HealthOptions::defaults();
  return h.of(k);
}

// 10 Hz single samples (the {"t", "v"} form) at t = 0, 0.1, ..., t_end.
ChannelBuffer stream_10hz(double t_end, double value_amplitude = 1) {
  ChannelBuffer b;
  for (int k = 0; k * 0.1 <= t_end + 1e-9; ++k)
    EXPECT_TRUE(b.push(one(k / 10.0, value_amplitude * std::sin(k)), std::nullopt).accepted);
  return b;
}

TEST(Health, AChannelNeverReceivedSaysSo) {
  const ChannelHealth h = evaluate_health(ChannelBuffer{}, kSheave4, opts(kSheave4.kind), 10);
  EXPECT_FALSE(h.valid);
  ASSERT_EQ(h.problems.size(), 1u);
  EXPECT_EQ(h.problems[0].kind, HealthProblemKind::kNeverReceived);
  EXPECT_EQ(h.problems[0].message, "sheave-4-deflection: never received");
}

// The stale rule: age > max(stale_factor * usual interval, min_stale_s) = max(5 * 0.1, 0.5).
TEST(Health, A10HzStreamStoppingAt5sIsFineAt5p2AndStaleAt6) {
  const ChannelBuffer b = stream_10hz(5.0);
  ASSERT_DOUBLE_EQ(*b.latest_time_s(), 5.0);
  const ChannelHealth at_5_2 = evaluate_health(b, kSpeed, opts(kSpeed.kind), 5.2);
  EXPECT_TRUE(at_5_2.valid);
  EXPECT_FALSE(at_5_2.has(HealthProblemKind::kStale));
  const ChannelHealth at_5_4 = evaluate_health(b, kSpeed, opts(kSpeed.kind), 5.4);
  EXPECT_TRUE(at_5_4.valid);
  const ChannelHealth at_6 = evaluate_health(b, kSpeed, opts(kSpeed.kind), 6.0);
  EXPECT_FALSE(at_6.valid);
  ASSERT_EQ(at_6.problems.size(), 1u);
  EXPECT_EQ(at_6.problems[0].kind, HealthProblemKind::kStale);
  EXPECT_EQ(at_6.problems[0].message, "winder-speed: no samples for 1 s (usual interval 0.1 s)");
  EXPECT_DOUBLE_EQ(at_6.problems[0].value, 1.0);
  EXPECT_NEAR(at_6.problems[0].limit, 0.5, 1e-9);
}

TEST(Health, TheStaleFloorAppliesToFastStreams) {
  ChannelBuffer b;  // 1 kHz in blocks of 10 ms: usual interval 0.01 s, 5x = 0.05 < 0.5 floor
  std::vector<std::optional<double>> v(10);
  for (int k = 0; k < 100; ++k) {
    for (size_t i = 0; i < v.size(); ++i) v[i] = std::sin(static_cast<double>(k * 10 + static_cast<int>(i)));
    SampleBlock blk;
    blk.t0_s = 0.01 * k;
    blk.dt_s = 0.001;
    blk.values = v;
    ASSERT_TRUE(b.push(blk, std::nullopt).accepted);
  }
  const double last = *b.latest_time_s();
  EXPECT_FALSE(evaluate_health(b, kSheave4, opts(kSheave4.kind), last + 0.4).has(HealthProblemKind::kStale));
  EXPECT_TRUE(evaluate_health(b, kSheave4, opts(kSheave4.kind), last + 0.6).has(HealthProblemKind::kStale));
}

TEST(Health, SeqJumpsAboveTheShareMakeAChannelGapped) {
  ChannelBuffer b;
  // 10 Hz over 10 s with seq; every 10th message lost: 10 of 101 missing > 5 %.
  for (int k = 0; k < 101; ++k)
    if (k % 10 != 5) {
      ASSERT_TRUE(b.push(one(k / 10.0, std::sin(k), static_cast<uint64_t>(k)), std::nullopt).accepted);
    }
  const ChannelHealth h = evaluate_health(b, kSpeed, opts(kSpeed.kind), 10.0);
  ASSERT_TRUE(h.has(HealthProblemKind::kGapped));
  EXPECT_FALSE(h.valid);
  EXPECT_EQ(h.problems[0].message,
            "winder-speed: 9.9 % of samples missing over the last 10 s (10 seq jumps, 10 time gaps, 0 null samples)");
  EXPECT_EQ(b.counters().seq_gaps, 10u);
}

TEST(Health, NullsCountAsMissingAndAFewAreTolerated) {
  ChannelBuffer few, many;
  for (int k = 0; k < 101; ++k) {
    ASSERT_TRUE(few.push(one(k / 10.0, k % 50 == 7 ? std::nullopt : std::optional<double>(std::sin(k))), std::nullopt).accepted);
    ASSERT_TRUE(many.push(one(k / 10.0, k % 4 == 0 ? std::nullopt : std::optional<double>(std::sin(k))), std::nullopt).accepted);
  }
  EXPECT_TRUE(evaluate_health(few, kSpeed, opts(kSpeed.kind), 10.0).valid);  // 2 of 101
  const ChannelHealth h = evaluate_health(many, kSpeed, opts(kSpeed.kind), 10.0);
  ASSERT_TRUE(h.has(HealthProblemKind::kGapped));
  EXPECT_NEAR(h.problems[0].value, 100.0 * 26 / 101, 1e-9);
}

TEST(Health, AConstantPressureIsStuckAfterTheWindow) {
  ChannelBuffer b;
  for (int k = 0; k <= 300; ++k) ASSERT_TRUE(b.push(one(k / 100.0, 6.44), std::nullopt).accepted);  // 3 s at 100 Hz
  const ChannelHealth h = evaluate_health(b, kCylinder2, opts(kCylinder2.kind), 3.0);
  ASSERT_EQ(h.problems.size(), 1u);
  EXPECT_EQ(h.problems[0].kind, HealthProblemKind::kStuck);
  EXPECT_EQ(h.problems[0].message, "cylinder-2-pressure: value stuck at 6.44 MPa for 2 s");
}

TEST(Health, StuckNeedsAFullWindowAndNoVariation) {
  ChannelBuffer young, noisy;
  for (int k = 0; k <= 150; ++k) ASSERT_TRUE(young.push(one(k / 100.0, 6.44), std::nullopt).accepted);  // 1.5 s
  for (int k = 0; k <= 300; ++k)
    ASSERT_TRUE(noisy.push(one(k / 100.0, 6.44 + (k % 2 ? 1e-4 : 0)), std::nullopt).accepted);
  EXPECT_TRUE(evaluate_health(young, kCylinder2, opts(kCylinder2.kind), 1.5).valid);
  EXPECT_TRUE(evaluate_health(noisy, kCylinder2, opts(kCylinder2.kind), 3.0).valid);
}

TEST(Health, AConstantSpeedIsNotStuckByDefault) {
  ChannelBuffer b;
  for (int k = 0; k <= 300; ++k) ASSERT_TRUE(b.push(one(k / 100.0, 0.0), std::nullopt).accepted);
  EXPECT_TRUE(evaluate_health(b, kSpeed, opts(kSpeed.kind), 3.0).valid);
}

TEST(Health, AnOutOfRangeValueIsReportedWhileInTheWindow) {
  ChannelBuffer b;
  for (int k = 0; k <= 100; ++k)
    ASSERT_TRUE(b.push(one(k / 10.0, k == 50 ? 73.2 : 0.5 * std::sin(k)), std::nullopt).accepted);
  // The spike at 5.0 s is in the 1 s window ending at 5.5 s, not in the one ending at 10 s.
  ChannelBuffer upto;
  for (int k = 0; k <= 55; ++k)
    ASSERT_TRUE(upto.push(one(k / 10.0, k == 50 ? 73.2 : 0.5 * std::sin(k)), std::nullopt).accepted);
  const ChannelHealth h = evaluate_health(upto, kSheave4, opts(kSheave4.kind), 5.5);
  ASSERT_EQ(h.problems.size(), 1u);
  EXPECT_EQ(h.problems[0].kind, HealthProblemKind::kOutOfRange);
  EXPECT_EQ(h.problems[0].message, "sheave-4-deflection: 73.2 mm outside [-50, 50] mm");
  EXPECT_EQ(h.problems[0].value, 73.2);
  EXPECT_EQ(h.problems[0].limit, 50);
  EXPECT_TRUE(evaluate_health(b, kSheave4, opts(kSheave4.kind), 10.0).valid);
}

TEST(Health, NegativePressureIsOutOfRange) {
  ChannelBuffer b;
  for (int k = 0; k <= 20; ++k) ASSERT_TRUE(b.push(one(k / 10.0, k == 20 ? -0.3 : 6 + 0.01 * k), std::nullopt).accepted);
  const ChannelHealth h = evaluate_health(b, kCylinder2, opts(kCylinder2.kind), 2.0);
  ASSERT_TRUE(h.has(HealthProblemKind::kOutOfRange));
  EXPECT_EQ(h.problems[0].message, "cylinder-2-pressure: -0.3 MPa outside [0, 40] MPa");
  EXPECT_EQ(h.problems[0].limit, 0);
}

TEST(HealthOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(HealthOptions::defaults().valid(&error)) << error;
  HealthOptions h = HealthOptions::defaults();
  h.of(ChannelKind::kWinderSpeed).min_value = 30;
  EXPECT_FALSE(h.valid(&error));
}

}  // namespace
}  // namespace catenary::ingest

namespace catenary::ingest {
namespace {

// A source that says it is gone (a gateway's NDEATH) makes its channel stale at once, not
// after the 0.5 s the stale rule would wait; a sample newer than the death clears it.
TEST(Health, ASourceGoneIsStaleAtOnceUntilANewerSample) {
  Ingestor in({{kSpeed, 1, 0}}, BufferOptions{});
  for (int k = 0; k <= 50; ++k) ASSERT_TRUE(in.push(0, one(k / 10.0, 1.0), std::nullopt).accepted);
  EXPECT_TRUE(in.health(0, HealthOptions::defaults(), 5.05).valid);
  in.mark_source_gone(0, 5.05, "NDEATH of site/gw");
  EXPECT_TRUE(in.health(0, HealthOptions::defaults(), 5.0).valid);  // before the death
  const ChannelHealth h = in.health(0, HealthOptions::defaults(), 5.1);
  EXPECT_FALSE(h.valid);
  ASSERT_EQ(h.problems.size(), 1u);
  EXPECT_EQ(h.problems[0].kind, HealthProblemKind::kStale);
  EXPECT_EQ(h.problems[0].message, "winder-speed: NDEATH of site/gw");
  // Born again: a sample after the death clears it.
  ASSERT_TRUE(in.push(0, one(5.2, 1.0), std::nullopt).accepted);
  EXPECT_TRUE(in.health(0, HealthOptions::defaults(), 5.25).valid);
}

}  // namespace
}  // namespace catenary::ingest
