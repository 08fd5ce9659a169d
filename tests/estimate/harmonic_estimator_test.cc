#include "catenary/estimate/harmonic_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "catenary/model/resonance.h"
#include "reference_harmonic_fit.h"
#include "synthetic.h"

namespace catenary::estimate {
namespace {

using testing::feed;
using testing::kPaperCruiseMPerS;
using testing::kPaperRadiusM;

constexpr double kSigmaMm = 0.3;    // white noise of the accuracy case
constexpr double kWindowS = 20;
constexpr int kSeeds = 50;

std::vector<Harmonic> paper_like(double a2_mm) {
  // A run-out 1st harmonic, the 2nd of interest and a small 3rd (Table 2's sheaves carry
  // more than the 2nd harmonic).
  return {{1, 0.5, 0.3}, {2, a2_mm, -1.1}, {3, 0.3, 2.0}};
}

// Cramer-Rao bound of a sinusoid's amplitude in white noise at a known frequency:
// sigma_a = sigma sqrt(2 / N); of its phase: sigma_a / a. The harmonics are orthogonal over
// whole turns, so each keeps the single-sinusoid bound in the 11-parameter fit.
double crb_amplitude_mm(std::size_t n) { return kSigmaMm * std::sqrt(2.0 / double(n)); }

// The accuracy case: 500 Hz, sigma = 0.3 mm, 20 s window, constant speed.
// Per record, the spec asks |da| <= 2 % and |dphi| <= 2 deg. Where that is tighter than
// 4.5 sigma_CRB (a_2 < 0.95 mm for the amplitude, < 0.55 mm for the phase) no estimator can
// meet it on every record, so the per-record tolerance is max(spec, 4.5 sigma_CRB)
// (4.5 sigma: 300 draws leave a false failure chance of ~0.2 %). The efficiency check: the
// RMS error over 50 seeds within 1.3 sigma_CRB (an RMS of 50 normal draws scatters by
// 1/sqrt(100) = 10 %, so 1.3 is three standard deviations).
TEST(HarmonicEstimator, SecondHarmonicAtConstantSpeedReachesTheCramerRaoBound) {
  const auto profile = model::SpeedProfile::constant(kPaperCruiseMPerS, 100);
  const double f_rot = model::rotation_frequency_hz(kPaperCruiseMPerS, kPaperRadiusM);
  std::printf("a2_mm  crb_a_mm  rms_da_mm  ratio  crb_phi_deg  rms_dphi_deg  ratio  share_within_2pct  share_within_2deg\n");
  for (double a2 : {0.2, 0.5, 1.0, 2.0, 5.0, 10.0}) {
    double sum_da2 = 0, sum_dp2 = 0;
    int within_a = 0, within_p = 0;
    double crb_a = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      auto rotation = testing::paper_tracker();
      HarmonicEstimator groove({.window_s = kWindowS});
      const auto truth = paper_like(a2);
      feed(&rotation, groove, profile, truth, kWindowS + 1.0, kSigmaMm, unsigned(seed));
      const HarmonicEstimate est = groove.estimate(rotation);
      ASSERT_TRUE(est.valid) << est.reason;
      EXPECT_EQ(est.angle_source, RotationSource::kSpeed);
      EXPECT_NEAR(est.rotation_hz / f_rot, 1.0, 0.002);  // the 0.2 %
      crb_a = crb_amplitude_mm(est.sample_count);
      const double da = est.harmonic(2)->amplitude_mm - a2;
      const double dp = testing::phase_error_rad(est.harmonic(2)->phase_rad, truth[1].phase_rad);
      EXPECT_LE(std::abs(da), std::max(0.02 * a2, 4.5 * crb_a)) << "a2 " << a2 << " seed " << seed;
      EXPECT_LE(std::abs(dp), std::max(2.0 * std::numbers::pi / 180, 4.5 * crb_a / a2))
          << "a2 " << a2 << " seed " << seed;
      within_a += std::abs(da) <= 0.02 * a2;
      within_p += std::abs(dp) <= 2.0 * std::numbers::pi / 180;
      sum_da2 += da * da, sum_dp2 += dp * dp;
      // The residual is the noise: sigma within 3 % (N = 10^4 gives a 0.7 % scatter).
      EXPECT_NEAR(est.residual_rms_mm / kSigmaMm, 1.0, 0.03);
    }
    const double rms_da = std::sqrt(sum_da2 / kSeeds), rms_dp = std::sqrt(sum_dp2 / kSeeds);
    const double crb_p = crb_a / a2;
    std::printf("%5.1f  %8.5f  %9.5f  %5.2f  %11.4f  %12.4f  %5.2f  %17.2f  %17.2f\n", a2, crb_a,
                rms_da, rms_da / crb_a, crb_p * 180 / std::numbers::pi,
                rms_dp * 180 / std::numbers::pi, rms_dp / crb_p, double(within_a) / kSeeds,
                double(within_p) / kSeeds);
    EXPECT_LE(rms_da, 1.3 * crb_a) << "a2 " << a2;
    EXPECT_LE(rms_dp, 1.3 * crb_p) << "a2 " << a2;
    if (a2 >= 1.0) {
      EXPECT_EQ(within_a, kSeeds) << "the 2 % spec holds on every record from 1 mm";
    }
  }
}

// During the 0.75 m/s^2 ramp the harmonics stay harmonics of the angle, not of time: the
// fit against the measured angle keeps a_2 within the 5 %. The windows: the whole
// acceleration from rest (12.6 s, 4.2 turns) and a 20 s window of ramp and cruise.
TEST(HarmonicEstimator, SecondHarmonicDuringASpeedRampStaysWithinFivePercent) {
  model::TripProfile trip{670, kPaperCruiseMPerS, 0.75, 0.75, model::TripDirection::kDescending};
  const auto profile = model::SpeedProfile::trapezoidal(trip);
  for (double t_end : {kPaperCruiseMPerS / 0.75, 20.0}) {
    for (int seed = 1; seed <= 20; ++seed) {
      for (double a2 : {1.0, 4.53}) {
        auto rotation = testing::paper_tracker();
        HarmonicEstimator groove({.window_s = kWindowS});
        const auto truth = paper_like(a2);
        feed(&rotation, groove, profile, truth, t_end, kSigmaMm, unsigned(seed));
        const HarmonicEstimate est = groove.estimate(rotation);
        ASSERT_TRUE(est.valid) << est.reason;
        EXPECT_NEAR(est.harmonic(2)->amplitude_mm / a2, 1.0, 0.05) << "t_end " << t_end;
        EXPECT_NEAR(testing::phase_error_rad(est.harmonic(2)->phase_rad, truth[1].phase_rad), 0.0,
                    2.0 * std::numbers::pi / 180);
      }
    }
  }
}

// Backwards (ascending side, c < 0) the angle runs down and the same harmonics come out.
TEST(HarmonicEstimator, NegativeSpeedGivesTheSameHarmonics) {
  const auto profile = model::SpeedProfile::constant(-kPaperCruiseMPerS, 100);
  auto rotation = testing::paper_tracker();
  HarmonicEstimator groove;
  feed(&rotation, groove, profile, paper_like(2.0), 21, 0.0, 1);
  const HarmonicEstimate est = groove.estimate(rotation);
  ASSERT_TRUE(est.valid) << est.reason;
  EXPECT_NEAR(est.harmonic(2)->amplitude_mm, 2.0, 1e-6);
  EXPECT_NEAR(est.harmonic(2)->phase_rad, -1.1, 1e-6);
  EXPECT_NEAR(est.harmonic(4)->amplitude_mm, 0.0, 1e-6);
}

// Half the robust peak-to-peak: of a noise-free waveform it is half its true peak-to-peak;
// one 50 mm spike does not move it.
TEST(HarmonicEstimator, DeflectionAmplitudeIsHalfThePeakToPeakAndIgnoresASpike) {
  const auto truth = paper_like(4.53);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 100000; ++i) {
    const double e = testing::groove_mm(truth, 2 * std::numbers::pi * i / 100000.0);
    lo = std::min(lo, e), hi = std::max(hi, e);
  }
  const auto profile = model::SpeedProfile::constant(kPaperCruiseMPerS, 100);
  auto rotation = testing::paper_tracker();
  HarmonicEstimator groove;
  feed(&rotation, groove, profile, truth, 21, 0.0, 1);
  const double clean = groove.deflection_amplitude().amplitude_mm;
  // The 0.5 % quantiles of a waveform sampled uniformly in angle sit within a few 1e-3 of
  // its extremes (a peak is flat to second order): 0.5 %.
  EXPECT_NEAR(clean / (0.5 * (hi - lo)), 1.0, 0.005);
  groove.push(21.0005, 50.0);  // one spike
  EXPECT_NEAR(groove.deflection_amplitude().amplitude_mm, clean, 0.002 * clean);
}

// Publishing every second while the samples arrive (each sample summed once, chunks
// expiring) gives the fit of the same window computed in one go, to rounding.
TEST(HarmonicEstimator, IncrementalPublishingEqualsOneFitOfTheWindow) {
  const auto profile = model::SpeedProfile::trapezoidal(testing::paper_trip_profile());
  auto live_rotation = testing::paper_tracker();
  HarmonicEstimator live;
  HarmonicEstimate last;
  for (int s = 1; s <= 40; ++s) {
    // feed() restarts at t = 0, so feed a fresh pair to t = s and publish from the live one
    // by replaying only the new second.
    auto r = testing::paper_tracker();
    HarmonicEstimator g;
    testing::feed(&r, g, profile, paper_like(2.0), double(s), kSigmaMm, 3);
    for (const auto& x : g.window().samples())
      if (!live.window().last_t_s() || x.t_s > *live.window().last_t_s()) live.push(x.t_s, x.value);
    std::vector<double> c;
    for (double t = 0; t <= double(s) + 1e-9; t += 0.02) c.push_back(profile.at(t).speed_m_per_s);
    const auto from = std::size_t(std::lround((s - 1) / 0.02)) + (s > 1);
    live_rotation.push_speed(double(from) * 0.02, 0.02, std::span(c).subspan(from));
    last = live.estimate(live_rotation);
  }
  auto r = testing::paper_tracker();
  HarmonicEstimator once;
  testing::feed(&r, once, profile, paper_like(2.0), 40.0, kSigmaMm, 3);
  const HarmonicEstimate ref = once.estimate(r);
  ASSERT_TRUE(last.valid && ref.valid) << last.reason << ref.reason;
  EXPECT_EQ(last.sample_count, ref.sample_count);
  for (int n = 1; n <= 5; ++n) {
    EXPECT_NEAR(last.harmonic(n)->amplitude_mm, ref.harmonic(n)->amplitude_mm, 1e-9);
    EXPECT_NEAR(last.harmonic(n)->phase_rad, ref.harmonic(n)->phase_rad, 1e-7);
  }
  EXPECT_NEAR(last.harmonic(2)->amplitude_mm, 2.0, 0.02);
}

// The power sums give the normal equations of the full design matrix: along the paper's
// trip (ramps, cruise, a 25 s window that slides), published every second, the fit equals
// the rank-update fit of the reference implementation to rounding, over the same samples,
// and the chunked quantiles give the very same order statistics as sorting the window.
// Rounding: the normal equations of 10^4 rows are summed in another order, a relative
// 1e-15 on each entry; the condition number of the 11 x 11 system over whole turns is
// about 2, so 1e-9 mm on amplitudes (and 1e-9 rad on phases of amplitudes >= 0.3 mm) is
// loose by orders of magnitude while still catching any wrong Gram term.
TEST(HarmonicEstimator, PowerSumsGiveTheReferenceFitToRounding) {
  const auto profile = model::SpeedProfile::trapezoidal(testing::paper_trip_profile());
  const HarmonicOptions options{.window_s = 25, .harmonic_count = 6};
  auto rotation = testing::paper_tracker();
  HarmonicEstimator fast(options);
  // The same samples kept: the estimator's window is window_s + chunk_s (its oldest chunk whole).
  testing::ReferenceHarmonicFit reference(options, options.window_s + options.chunk_s);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, kSigmaMm);
  const auto truth = paper_like(3.0);
  int compared = 0;
  for (int b = 0; b < 900; ++b) {  // 90 s in 0.1 s blocks, as testing::feed sends them
    const double t0 = b * 0.1;
    std::vector<double> c(6), e(50);
    for (int i = 0; i <= 5; ++i) c[std::size_t(i)] = profile.at(t0 + i * 0.02).speed_m_per_s;
    rotation.push_speed(b > 0 ? t0 + 0.02 : t0, 0.02, std::span<const double>(c).subspan(b > 0 ? 1 : 0));
    for (int i = 0; i < 50; ++i)
      e[std::size_t(i)] = testing::groove_mm(truth, profile.at(t0 + i * 0.002).position_m / kPaperRadiusM) + noise(rng);
    ASSERT_TRUE(fast.push(t0, 0.002, e).ok());
    reference.push(t0, 0.002, e);
    if (b % 10 != 9) continue;
    const HarmonicEstimate x = fast.estimate(rotation), ref = reference.estimate(rotation);
    ASSERT_EQ(x.valid, ref.valid) << "t " << t0 << ": " << x.reason << " / " << ref.reason;
    EXPECT_EQ(x.sample_count, ref.sample_count);
    EXPECT_EQ(x.t_start_s, ref.t_start_s);
    EXPECT_EQ(x.deflection.amplitude_mm, ref.deflection.amplitude_mm) << "t " << t0;
    if (!x.valid) continue;
    ++compared;
    EXPECT_NEAR(x.offset_mm, ref.offset_mm, 1e-9);
    EXPECT_NEAR(x.residual_rms_mm, ref.residual_rms_mm, 1e-9);
    for (int n = 1; n <= 6; ++n) {
      EXPECT_NEAR(x.harmonic(n)->amplitude_mm, ref.harmonic(n)->amplitude_mm, 1e-9) << "n " << n;
      if (ref.harmonic(n)->amplitude_mm >= 0.3) {
        EXPECT_NEAR(testing::phase_error_rad(x.harmonic(n)->phase_rad, ref.harmonic(n)->phase_rad), 0.0, 1e-9);
      }
    }
  }
  // 2 turns (28.3 m) are covered 8.7 s into the 0.75 m/s^2 ramp: valid from the 9th publish.
  EXPECT_GE(compared, 80);
}

TEST(HarmonicEstimator, NaNAndNonIncreasingTimesAreRefusedWithAReason) {
  HarmonicEstimator groove;
  const std::vector<double> v{1.0, NAN, 2.0};
  PushResult r = groove.push(10.0, 0.002, v);
  EXPECT_EQ(r.accepted, 2u);
  EXPECT_EQ(r.refused, 1u);
  EXPECT_NE(r.reason.find("finite"), std::string::npos);
  r = groove.push(10.0, 0.002, v);  // the same times again
  EXPECT_EQ(r.accepted, 0u);
  EXPECT_NE(r.reason.find("increase"), std::string::npos);
  r = groove.push(11.0, -0.002, v);
  EXPECT_EQ(r.refused, 3u);
  EXPECT_NE(r.reason.find("dt"), std::string::npos);
  r = groove.push(NAN, 0.002, v);
  EXPECT_EQ(r.refused, 3u);
  EXPECT_EQ(groove.window().samples().size(), 2u);
}

TEST(HarmonicEstimator, TooFewTurnsOrNoAngleGiveNoEstimateButAReason) {
  auto rotation = testing::paper_tracker();
  HarmonicEstimator groove;
  EXPECT_FALSE(groove.estimate(rotation).valid);
  // 2 s at cruise is 1.3 turns, below the 2 required.
  const auto profile = model::SpeedProfile::constant(kPaperCruiseMPerS, 100);
  feed(&rotation, groove, profile, paper_like(1.0), 2.0, 0.1, 1);
  const auto est = groove.estimate(rotation);
  EXPECT_FALSE(est.valid);
  EXPECT_NE(est.reason.find("revolutions"), std::string::npos);
  // Deflection without any speed: no angle.
  HarmonicEstimator lonely;
  feed(nullptr, lonely, profile, paper_like(1.0), 21.0, 0.1, 1);
  EXPECT_FALSE(lonely.estimate(testing::paper_tracker()).valid);
  EXPECT_FALSE(lonely.estimate(testing::paper_tracker()).reason.empty());
}

TEST(HarmonicEstimator, OptionsValidateThemselves) {
  EXPECT_TRUE(HarmonicOptions{}.problems().empty());
  EXPECT_FALSE(HarmonicOptions{.window_s = 0}.problems().empty());
  EXPECT_FALSE(HarmonicOptions{.harmonic_count = 0}.problems().empty());
  EXPECT_FALSE(HarmonicOptions{.robust_quantile = 0.6}.problems().empty());
}

}  // namespace
}  // namespace catenary::estimate
