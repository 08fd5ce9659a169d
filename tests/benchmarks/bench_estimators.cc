// Throughput of the live estimators in samples per second per core, at the daemon's rates:
// deflection 500 Hz in 0.1 s blocks, speed 50 Hz, pressures 4 x 50 Hz, estimates published
// at 1 Hz. Baselines measured in the same run: copying the same samples into the sliding
// window and nothing else, and the groove-harmonic fit as it was (rank updates of the full
// design matrix, quantiles over the whole window: tests/estimate/reference_harmonic_fit.h).
// The daemon's whole sensor load is a few thousand samples/s: cost = load / throughput.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/fallback_state.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/estimate/trip_detector.h"
#include "catenary/ingest/health.h"
#include "catenary/model/speed_profile.h"
#include "../estimate/reference_harmonic_fit.h"

namespace {

using namespace catenary::estimate;

constexpr double kRadiusM = 2.25, kSpeedMPerS = 9.47;
constexpr double kDeflectionHz = 500, kSpeedHz = 50, kBlockS = 0.1;
constexpr int kDeflectionPerBlock = 50, kSpeedPerBlock = 5, kBlocksPerPublish = 10;

// One block of deflection (sheave wobble + noise) starting at block b.
std::vector<double> deflection_block(int b, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> e(kDeflectionPerBlock);
  for (int i = 0; i < kDeflectionPerBlock; ++i) {
    const double t = b * kBlockS + i / kDeflectionHz;
    const double theta = kSpeedMPerS * t / kRadiusM;
    e[std::size_t(i)] = 4.53 * std::sin(2 * theta - 0.7) + 2.2 * std::sin(theta) + noise(rng);
  }
  return e;
}

// Pre-generated blocks, replayed with shifted times so the generator is not measured.
struct Blocks {
  std::vector<std::vector<double>> e;
  Blocks() {
    std::mt19937 rng(1);
    for (int b = 0; b < 400; ++b) e.push_back(deflection_block(b, rng));
  }
};
const Blocks& blocks() {
  static const Blocks b;
  return b;
}

void BM_BaselineCopyIntoWindow(benchmark::State& state) {
  SampleWindow window(20);
  int b = 0;
  for (auto _ : state) {
    const auto& e = blocks().e[std::size_t(b) % blocks().e.size()];
    benchmark::DoNotOptimize(window.push(b * kBlockS, 1 / kDeflectionHz, e));
    ++b;
  }
  state.SetItemsProcessed(state.iterations() * kDeflectionPerBlock);
}
BENCHMARK(BM_BaselineCopyIntoWindow);

// Speed and deflection pushed per block, the 11-parameter fit over 20 s (10^4 samples)
// published every 1 s: items are deflection samples. The same loop for the estimator and
// for the reference fit it replaced (the baseline of the speed-up).
template <typename Fit>
void push_and_publish(benchmark::State& state, Fit groove) {
  RotationTrackerOptions o;
  o.wheel_radius_m = kRadiusM;
  RotationTracker rotation(o);
  const std::vector<double> speed(kSpeedPerBlock + 1, kSpeedMPerS);
  int b = 0;
  // Warm up to a full window.
  for (; b < 220; ++b) {
    rotation.push_speed(b * kBlockS + (b ? 1 / kSpeedHz : 0), 1 / kSpeedHz,
                        std::span(speed).subspan(b ? 1 : 0));
    groove.push(b * kBlockS, 1 / kDeflectionHz, blocks().e[std::size_t(b) % blocks().e.size()]);
  }
  for (auto _ : state) {
    rotation.push_speed(b * kBlockS + 1 / kSpeedHz, 1 / kSpeedHz, std::span(speed).subspan(1));
    groove.push(b * kBlockS, 1 / kDeflectionHz, blocks().e[std::size_t(b) % blocks().e.size()]);
    if (b % kBlocksPerPublish == 0) benchmark::DoNotOptimize(groove.estimate(rotation));
    ++b;
  }
  state.SetItemsProcessed(state.iterations() * kDeflectionPerBlock);
}
void BM_HarmonicEstimatorPushAndPublish(benchmark::State& state) {
  push_and_publish(state, HarmonicEstimator());
}
BENCHMARK(BM_HarmonicEstimatorPushAndPublish);
// Baseline: the rank-update fit with its sums kept per chunk (as the estimator was, on the
// corrected tracker), the same window of samples.
void BM_BaselineReferenceHarmonicFitPushAndPublish(benchmark::State& state) {
  push_and_publish(state, catenary::testing::ReferenceHarmonicFit({}, HarmonicOptions{}.window_s + 1.0));
}
BENCHMARK(BM_BaselineReferenceHarmonicFitPushAndPublish);
// Baseline: the same fit summing the whole window at every publish, which is what the
// daemon ran once the tracker's 120 s history was full (the 0.86 M samples/s).
void BM_BaselineReferenceBatchFitPushAndPublish(benchmark::State& state) {
  push_and_publish(state, catenary::testing::ReferenceHarmonicFit({}, 0, true));
}
BENCHMARK(BM_BaselineReferenceBatchFitPushAndPublish);

// Half the robust peak-to-peak alone (two nth_element over 10^4 samples) at 1 Hz.
void BM_DeflectionAmplitudePublish(benchmark::State& state) {
  HarmonicEstimator groove;
  for (int b = 0; b < 220; ++b)
    groove.push(b * kBlockS, 1 / kDeflectionHz, blocks().e[std::size_t(b) % blocks().e.size()]);
  for (auto _ : state) benchmark::DoNotOptimize(groove.deflection_amplitude());
  state.SetItemsProcessed(state.iterations() * kDeflectionPerBlock * kBlocksPerPublish);
}
BENCHMARK(BM_DeflectionAmplitudePublish);

// Display spectrum of a 20 s window (10^4 samples, no padding) once per second: items are
// the 500 samples that arrive per second.
void BM_DisplaySpectrumPublish(benchmark::State& state) {
  SpectrumAnalyzer analyzer;
  std::vector<double> x;
  for (int b = 0; b < 200; ++b) x.insert(x.end(), blocks().e[std::size_t(b)].begin(), blocks().e[std::size_t(b)].end());
  for (auto _ : state) benchmark::DoNotOptimize(analyzer.amplitude(x, 1 / kDeflectionHz, 1, nullptr));
  state.SetItemsProcessed(state.iterations() * std::int64_t(kDeflectionHz));
}
BENCHMARK(BM_DisplaySpectrumPublish);

// Rotation from the spectrum (4x padding, harmonic sum) once per second, for a hoist
// without speed or position stream.
void BM_SpectrumRotationPublish(benchmark::State& state) {
  SpectrumAnalyzer analyzer;
  std::vector<double> x;
  for (int b = 0; b < 200; ++b) x.insert(x.end(), blocks().e[std::size_t(b)].begin(), blocks().e[std::size_t(b)].end());
  for (auto _ : state) {
    const auto s = analyzer.amplitude(x, 1 / kDeflectionHz, 4, nullptr);
    benchmark::DoNotOptimize(rotation_from_spectrum(*s, {.min_hz = 0.1, .max_hz = 1.5}));
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(kDeflectionHz));
}
BENCHMARK(BM_SpectrumRotationPublish);

// Four cylinders at 50 Hz, one sample each per push (separate topics), estimate at 1 Hz.
void BM_TensionEstimator(benchmark::State& state) {
  TensionOptions o;
  o.cylinders.assign(4, {0.0201, 0.0});
  TensionEstimator tension(o);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(6.44, 0.01);
  std::vector<double> p(1024);
  for (double& v : p) v = noise(rng);
  std::int64_t i = 0;
  for (auto _ : state) {
    const double t = double(i / 4) / 50.0;
    benchmark::DoNotOptimize(tension.push_pressure(std::size_t(i % 4), t, 0.0, std::span(&p[std::size_t(i) % p.size()], 1)));
    if (i % 200 == 0) benchmark::DoNotOptimize(tension.estimate());
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TensionEstimator);

// Snapshots of 4 pressures at 10 Hz, evaluated over 60 s (600 snapshots) at 1 Hz: items
// are pressure samples (4 per snapshot).
void BM_EndStopDetector(benchmark::State& state) {
  EndStopDetector detector(4);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  auto snapshot = [&](int i) {
    const double common = 6.44 * (1 + 0.076 * std::sin(2 * std::numbers::pi * i / 800.0));
    return std::vector<double>{1.31 * common + noise(rng), 0.89 * common + noise(rng),
                               0.91 * common + noise(rng), 0.89 * common + noise(rng)};
  };
  std::vector<std::vector<double>> snaps;
  for (int i = 0; i < 1000; ++i) snaps.push_back(snapshot(i));
  int i = 0;
  for (; i < 600; ++i) detector.push(i / 10.0, snaps[std::size_t(i)]);
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.push(i / 10.0, snaps[std::size_t(i) % snaps.size()]));
    if (i % 10 == 0) benchmark::DoNotOptimize(detector.evaluate());
    ++i;
  }
  state.SetItemsProcessed(state.iterations() * 4);
}
BENCHMARK(BM_EndStopDetector);

// The speed of trips one after another (the paper's 83 s trip and 20 s at rest), at 50 Hz
// in 0.1 s blocks: items are speed samples.
const std::vector<double>& trip_speeds() {
  static const std::vector<double> c = [] {
    catenary::model::TripProfile trip{670, kSpeedMPerS, 0.75, 0.75, catenary::model::TripDirection::kDescending};
    const auto profile = catenary::model::SpeedProfile::trapezoidal(trip);
    std::vector<double> v;
    for (double t = 0; t < profile.duration_s() + 20; t += 1 / kSpeedHz) v.push_back(profile.at(t).speed_m_per_s);
    return v;
  }();
  return c;
}

void BM_TripDetector(benchmark::State& state) {
  TripDetector trips;
  const auto& c = trip_speeds();
  const std::size_t per_trip = c.size() / kSpeedPerBlock;
  std::int64_t b = 0;
  for (auto _ : state) {
    const std::size_t in_trip = std::size_t(b) % per_trip;
    trips.push_speed(double(b) * kBlockS, 1 / kSpeedHz, std::span(c).subspan(in_trip * kSpeedPerBlock, kSpeedPerBlock));
    if (in_trip == 0) benchmark::DoNotOptimize(trips.take_completed());
    ++b;
  }
  state.SetItemsProcessed(state.iterations() * kSpeedPerBlock);
}
BENCHMARK(BM_TripDetector);

// The fallback on the mean tension at 50 Hz through the same trips (Eq. 3 with the paper's
// masses folded into one m_t), a spectrum rotation each second: items are tension samples.
void BM_FallbackState(benchmark::State& state) {
  FallbackOptions o;
  o.hoist.main_rope_count = 4, o.hoist.tail_rope_count = 3;
  o.hoist.main_rope_density_kg_per_m = 7.86, o.hoist.tail_rope_density_kg_per_m = 10.45;
  o.hoist.sheave_equivalent_mass_kg = 7250, o.hoist.wheel_radius_m = kRadiusM;
  FallbackStateEstimator fallback(o);
  const auto& c = trip_speeds();
  std::vector<double> p(c.size());
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 100.0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double a_up = i > 0 ? -(c[i] - c[i - 1]) * kSpeedHz : 0.0, m_t = 60000;
    p[i] = (m_t * (9.81 + a_up) - 7250 * 9.81) / 4 + noise(rng);
  }
  const std::size_t per_trip = c.size() / kSpeedPerBlock;
  std::int64_t b = 0;
  for (auto _ : state) {
    const std::size_t in_trip = std::size_t(b) % per_trip;
    const double t0 = double(b) * kBlockS;
    fallback.push_mean_tension(t0, 1 / kSpeedHz, std::span(p).subspan(in_trip * kSpeedPerBlock, kSpeedPerBlock));
    if (b % kBlocksPerPublish == 0) {
      const double f = std::abs(c[in_trip * kSpeedPerBlock]) / (2 * std::numbers::pi * kRadiusM);
      fallback.push_spectrum_rotation(t0, 20, f > 0.05 ? std::optional(f) : std::nullopt);
      benchmark::DoNotOptimize(fallback.estimate(t0));
      benchmark::DoNotOptimize(fallback.take_completed_trips());
    }
    ++b;
  }
  state.SetItemsProcessed(state.iterations() * kSpeedPerBlock);
}
BENCHMARK(BM_FallbackState);

// Sensor health of one 500 Hz deflection channel (60 s stored, 0.1 s blocks) once per
// publish: evaluate_health, whose windows (gap 10 s, stuck 2 s, range 1 s) are read from the
// buffer's per-group summaries, against the baseline measured in the same run, one pass
// over each window's samples as evaluate_health did before. Items are evaluations.
catenary::ingest::ChannelBuffer health_buffer() {
  using namespace catenary::ingest;
  ChannelBuffer b;
  for (int k = 0; k < 650; ++k) {
    SampleBlock block;
    block.t0_s = 1765650000.0 + k * kBlockS, block.dt_s = 1 / kDeflectionHz;
    for (double v : blocks().e[std::size_t(k) % blocks().e.size()]) block.values.emplace_back(v);
    b.push(block, std::nullopt);
  }
  return b;
}
void BM_HealthEvaluate(benchmark::State& state) {
  using namespace catenary::ingest;
  const ChannelBuffer b = health_buffer();
  const HealthOptions o = HealthOptions::defaults();
  const ChannelId channel{ChannelKind::kSheaveDeflection, 1};
  const double t = *b.latest_time_s() + 0.05;
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_health(b, channel, o.of(channel.kind), t));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HealthEvaluate);
void BM_BaselineHealthDirectPass(benchmark::State& state) {
  using namespace catenary::ingest;
  const ChannelBuffer b = health_buffer();
  const KindHealthOptions o = HealthOptions::defaults().of(ChannelKind::kSheaveDeflection);
  const auto& samples = b.samples();
  const double last = *b.latest_time_s();
  for (auto _ : state) {
    std::uint64_t stored = 0, nulls = 0;
    for (std::size_t i = b.lower_bound(last - o.gap_window_s); i < samples.size(); ++i) {
      ++stored;
      if (!samples[i].value) ++nulls;
    }
    std::size_t present = 0;
    double lo = 0, hi = 0;
    for (std::size_t i = b.lower_bound(last - o.stuck_window_s); i < samples.size(); ++i) {
      if (!samples[i].value) continue;
      const double v = *samples[i].value;
      lo = present == 0 ? v : std::min(lo, v), hi = present == 0 ? v : std::max(hi, v);
      ++present;
    }
    double excess = 0;
    for (std::size_t i = b.lower_bound(last - o.range_window_s); i < samples.size(); ++i) {
      if (!samples[i].value) continue;
      const double v = *samples[i].value;
      excess = std::max(excess, v > o.max_value ? v - o.max_value : v < o.min_value ? o.min_value - v : 0);
    }
    benchmark::DoNotOptimize(stored + nulls + present);
    benchmark::DoNotOptimize(lo + hi + excess);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BaselineHealthDirectPass);

}  // namespace

BENCHMARK_MAIN();
