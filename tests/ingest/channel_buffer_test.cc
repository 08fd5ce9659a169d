#include "catenary/ingest/channel_buffer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace catenary::ingest {
namespace {

SampleBlock block(double t0, double dt, std::vector<std::optional<double>> v,
                  std::optional<uint64_t> seq = std::nullopt) {
  SampleBlock b;
  b.t0_s = t0;
  b.dt_s = dt;
  b.values = std::move(v);
  b.seq = seq;
  return b;
}

constexpr double kT = 1765650000.0;

TEST(ChannelBuffer, ContiguousBlocksAreStoredWithTheirEventTimes) {
  ChannelBuffer b;
  EXPECT_TRUE(b.push(block(kT, 0.5, {1.0, 2.0}), std::nullopt).accepted);
  EXPECT_TRUE(b.push(block(kT + 1.0, 0.5, {3.0, std::nullopt}), std::nullopt).accepted);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b.samples()[0].t_s, kT);
  EXPECT_EQ(b.samples()[1].t_s, kT + 0.5);
  EXPECT_EQ(b.samples()[2].t_s, kT + 1.0);
  EXPECT_EQ(b.samples()[3].t_s, kT + 1.5);
  EXPECT_EQ(*b.samples()[2].value, 3.0);
  EXPECT_FALSE(b.samples()[3].value.has_value());  // null stays missing
  EXPECT_EQ(b.latest_value()->value, 3.0);
  EXPECT_EQ(*b.latest_time_s(), kT + 1.5);
  EXPECT_EQ(b.counters().accepted_messages, 2u);
  EXPECT_EQ(b.counters().accepted_samples, 4u);
  EXPECT_EQ(b.counters().null_samples, 1u);
  EXPECT_EQ(b.counters().time_gaps, 0u);
  EXPECT_EQ(*b.usual_interval_s(), 1.0);
  EXPECT_EQ(*b.sample_interval_s(), 0.5);
}

TEST(ChannelBuffer, SeqJumpIsAGapAndIsCounted) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.1, {1.0}, 1), std::nullopt).accepted);
  ASSERT_TRUE(b.push(block(kT + 0.1, 0.1, {1.0}, 2), std::nullopt).accepted);
  const PushOutcome o = b.push(block(kT + 0.5, 0.1, {1.0}, 6), std::nullopt);
  EXPECT_TRUE(o.accepted);
  EXPECT_EQ(o.seq_missing, 3u);
  EXPECT_NEAR(o.time_gap_s, 0.3, 1e-6);  // epoch seconds carry ~2e-7 s resolution
  EXPECT_EQ(b.counters().seq_gaps, 1u);
  EXPECT_EQ(b.counters().seq_missing_blocks, 3u);
  EXPECT_EQ(b.counters().time_gaps, 1u);
  ASSERT_EQ(b.gap_events().size(), 1u);
  EXPECT_EQ(b.gap_events()[0].lost_samples, 3u);
  EXPECT_TRUE(b.gap_events()[0].seq_jump);
  EXPECT_TRUE(b.gap_events()[0].time_gap);
}

TEST(ChannelBuffer, SeqJumpWithoutTimeGapIsStillRecorded) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.1, {1.0, 2.0}, 7), std::nullopt).accepted);
  const PushOutcome o = b.push(block(kT + 0.2, 0.1, {1.0, 2.0}, 9), std::nullopt);
  EXPECT_EQ(o.seq_missing, 1u);
  EXPECT_EQ(o.time_gap_s, 0.0);
  ASSERT_EQ(b.gap_events().size(), 1u);
  EXPECT_EQ(b.gap_events()[0].lost_samples, 2u);  // one block of two samples
  EXPECT_FALSE(b.gap_events()[0].time_gap);
}

TEST(ChannelBuffer, RepeatedSeqIsADuplicateAndIsDropped) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.1, {1.0}, 41), std::nullopt).accepted);
  ASSERT_TRUE(b.push(block(kT + 0.1, 0.1, {2.0}, 42), std::nullopt).accepted);
  const PushOutcome o = b.push(block(kT + 0.1, 0.1, {2.0}, 42), std::nullopt);
  EXPECT_FALSE(o.accepted);
  EXPECT_EQ(o.reason, Rejection::kDuplicate);
  EXPECT_EQ(b.size(), 2u);
  EXPECT_EQ(b.counters()[Rejection::kDuplicate], 1u);
  EXPECT_EQ(b.counters()[Rejection::kOutOfOrder], 0u);  // counted once, as a duplicate
  EXPECT_EQ(b.counters().messages, 3u);
}

TEST(ChannelBuffer, SeqGoingBackIsARestartAndIsAcceptedWhenTimesAreInOrder) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.1, {1.0}, 1000), std::nullopt).accepted);
  const PushOutcome o = b.push(block(kT + 0.1, 0.1, {1.0}, 0), std::nullopt);
  EXPECT_TRUE(o.accepted);
  EXPECT_EQ(b.counters().seq_restarts, 1u);
  EXPECT_EQ(b.counters().seq_gaps, 0u);
}

TEST(ChannelBuffer, OverlappingOrOlderBlocksAreRefusedAsOutOfOrder) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.01, {1, 2, 3, 4, 5}), std::nullopt).accepted);  // ends kT+0.04
  EXPECT_EQ(b.push(block(kT + 0.04, 0.01, {6.0}), std::nullopt).reason, Rejection::kOutOfOrder);
  EXPECT_EQ(b.push(block(kT - 1, 0.01, {6.0}), std::nullopt).reason, Rejection::kOutOfOrder);
  EXPECT_EQ(b.counters()[Rejection::kOutOfOrder], 2u);
  EXPECT_EQ(b.size(), 5u);
}

TEST(ChannelBuffer, JitterBelowHalfAnIntervalIsTolerated) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.01, {1.0, 2.0}), std::nullopt).accepted);  // last kT+0.01
  EXPECT_EQ(b.push(block(kT + 0.014, 0.01, {3.0}), std::nullopt).reason, Rejection::kOutOfOrder);
  EXPECT_TRUE(b.push(block(kT + 0.016, 0.01, {3.0}), std::nullopt).accepted);
  EXPECT_EQ(b.counters().time_gaps, 0u);
}

TEST(ChannelBuffer, TimesFarFromTheReferenceAreRefused) {
  ChannelBuffer b;  // max_future_s 5, max_past_s 60
  EXPECT_EQ(b.push(block(kT + 5.5, 0.1, {1.0}), kT).reason, Rejection::kTooFarFuture);
  EXPECT_EQ(b.push(block(kT - 61, 0.1, {1.0}), kT).reason, Rejection::kTooFarPast);
  EXPECT_TRUE(b.push(block(kT - 59, 0.1, {1.0}), kT).accepted);
  EXPECT_TRUE(b.push(block(kT + 4.9, 0.1, {1.0}), kT).accepted);
  EXPECT_EQ(b.counters()[Rejection::kTooFarFuture], 1u);
  EXPECT_EQ(b.counters()[Rejection::kTooFarPast], 1u);
}

TEST(ChannelBuffer, AJumpFarBeyondTheLatestTimeIsRefusedWithoutAReference) {
  ChannelBuffer b;
  ASSERT_TRUE(b.push(block(kT, 0.1, {1.0}), std::nullopt).accepted);
  EXPECT_EQ(b.push(block(kT + 3601, 0.1, {1.0}), std::nullopt).reason, Rejection::kTooFarFuture);
  EXPECT_TRUE(b.push(block(kT + 3599, 0.1, {1.0}), std::nullopt).accepted);
}

TEST(ChannelBuffer, AClockStepBackIsFollowedAfterTheResyncTime) {
  BufferOptions o;
  o.resync_after_s = 2;
  ChannelBuffer b(o);
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(b.push(block(kT + 0.1 * i, 0.1, {1.0}), std::nullopt).accepted);
  // The sensor clock steps back by 100 s and continues at 10 Hz.
  int refused = 0;
  bool resynced = false;
  for (int i = 0; i < 30 && !resynced; ++i) {
    const PushOutcome r = b.push(block(kT - 100 + 0.1 * i, 0.1, {2.0}), std::nullopt);
    if (!r.accepted) ++refused;
    resynced = r.resynced;
  }
  EXPECT_TRUE(resynced);
  EXPECT_EQ(refused, 20);  // the run has to span 2 s: 21 blocks of 0.1 s
  EXPECT_EQ(b.counters().resyncs, 1u);
  EXPECT_EQ(b.size(), 1u);
  EXPECT_NEAR(*b.latest_time_s(), kT - 98, 1e-6);
}

TEST(ChannelBuffer, InvalidBlocksAreRefusedByTheCoreToo) {
  ChannelBuffer b;
  EXPECT_EQ(b.push(block(kT, 0, {1.0, 2.0}), std::nullopt).reason, Rejection::kBadDt);
  EXPECT_EQ(b.push(block(kT, -0.1, {1.0}), std::nullopt).reason, Rejection::kBadDt);
  EXPECT_EQ(b.push(block(kT, 0.1, {1.0, std::nan("")}), std::nullopt).reason, Rejection::kNonFinite);
  EXPECT_EQ(b.push(block(INFINITY, 0.1, {1.0}), std::nullopt).reason, Rejection::kBadTime);
  EXPECT_EQ(b.push(block(kT, 0.1, {}), std::nullopt).reason, Rejection::kNoSamples);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_FALSE(b.ever_received());
  EXPECT_EQ(b.counters().total_rejected(), 5u);
}

TEST(ChannelBuffer, OneHourAt1kHzStaysWithinTheHorizon) {
  ChannelBuffer b;  // horizon 60 s
  const double dt = 0.001;
  std::vector<std::optional<double>> values(100);
  for (size_t i = 0; i < values.size(); ++i) values[i] = std::sin(0.1 * static_cast<double>(i));
  size_t max_size = 0;
  for (int k = 0; k < 36000; ++k) {  // 3600 s in blocks of 0.1 s
    SampleBlock blk = block(kT + 0.1 * k, dt, values, static_cast<uint64_t>(k));
    ASSERT_TRUE(b.push(blk, kT + 0.1 * k + 0.1).accepted) << k;
    max_size = std::max(max_size, b.size());
  }
  EXPECT_LE(max_size, 60001u);
  EXPECT_GE(b.size(), 59900u);
  EXPECT_LE(b.samples().back().t_s - b.samples().front().t_s, 60.0);
  EXPECT_EQ(b.counters().accepted_samples, 3600000u);
  EXPECT_EQ(b.counters().time_gaps, 0u);
  EXPECT_EQ(b.counters().seq_gaps, 0u);
}

TEST(ChannelBuffer, TheHardSampleCapHoldsWhateverTheRate) {
  BufferOptions o;
  o.max_samples = 1000;
  ChannelBuffer b(o);
  std::vector<std::optional<double>> values(500, 1.0);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(b.push(block(kT + 0.05 * k, 0.0001, values), std::nullopt).accepted);
  EXPECT_EQ(b.size(), 1000u);
  EXPECT_NEAR(b.samples().back().t_s, kT + 0.45 + 499 * 0.0001, 1e-6);
}

TEST(BufferOptions, InvalidOptionsAreNamed) {
  BufferOptions o;
  std::string error;
  EXPECT_TRUE(o.valid(&error));
  o.horizon_s = 0;
  EXPECT_FALSE(o.valid(&error));
  EXPECT_NE(error.find("horizon_s"), std::string::npos);
}

// summary() against one pass over the same samples, for ranges of every kind (inside one
// group, across groups, the whole buffer), while samples are evicted by the horizon and by
// max_samples, and after a resync clears the buffer.
WindowSummary direct_summary(const ChannelBuffer& b, size_t first, size_t last) {
  WindowSummary w;
  for (size_t i = first; i < last; ++i) {
    const Sample& s = b.samples()[i];
    if (!s.value) {
      ++w.nulls;
      continue;
    }
    w.lo = w.present == 0 ? *s.value : std::min(w.lo, *s.value);
    w.hi = w.present == 0 ? *s.value : std::max(w.hi, *s.value);
    ++w.present;
  }
  return w;
}

TEST(ChannelBuffer, SummaryEqualsOnePassOverTheSamples) {
  BufferOptions o;
  o.horizon_s = 3;
  o.max_samples = 700;
  ChannelBuffer b(o);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> size(1, 90), pick(0, 99);
  std::normal_distribution<double> noise(0, 1);
  double t = kT;
  const double dt = 0.002;
  for (int k = 0; k < 400; ++k) {
    std::vector<std::optional<double>> v(size_t(size(rng)));
    for (auto& x : v) {
      const int p = pick(rng);
      if (p < 5) x = std::nullopt;
      else if (p < 15) x = 0.0;  // ties (and a constant stretch)
      else x = std::round(noise(rng) * 4) / 4;
    }
    if (k == 250) t += 100;  // a jump ahead: a new stretch, the old samples leave at once
    ASSERT_TRUE(b.push(block(t, dt, v), std::nullopt).accepted);
    t += double(v.size()) * dt;
    const size_t n = b.size();
    std::uniform_int_distribution<size_t> index(0, n);
    for (int q = 0; q < 6; ++q) {
      size_t first = index(rng), last = index(rng);
      if (q == 0) first = 0, last = n;
      if (first > last) std::swap(first, last);
      const WindowSummary got = b.summary(first, last), want = direct_summary(b, first, last);
      ASSERT_EQ(got.present, want.present) << k << " [" << first << ", " << last << ")";
      ASSERT_EQ(got.nulls, want.nulls);
      ASSERT_EQ(got.lo, want.lo);
      ASSERT_EQ(got.hi, want.hi);
    }
  }
}

}  // namespace
}  // namespace catenary::ingest
