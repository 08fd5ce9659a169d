#include "catenary/estimate/amplitude_spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "catenary/model/resonance.h"
#include "synthetic.h"

namespace catenary::estimate {
namespace {

std::vector<double> sine(double a, double f, double dt, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 1.5 + a * std::sin(2 * std::numbers::pi * f * double(i) * dt + 0.4);
  return x;
}

// Amplitude correction by the Hann coherent gain: a sine centred on a bin reads its
// amplitude (the symmetric window of length n differs from the periodic one by O(1/n)).
// Between bins the Hann scalloping loss is at most 15 %.
TEST(AmplitudeSpectrum, ASineReadsItsAmplitude) {
  SpectrumAnalyzer analyzer;
  std::string error;
  const std::size_t n = 8192;
  const double dt = 0.002, df = 1 / (double(n) * dt);
  const auto s = analyzer.amplitude(sine(2.0, 100 * df, dt, n), dt, 1, &error);
  ASSERT_TRUE(s) << error;
  EXPECT_NEAR(s->bin_hz, df, 1e-12);
  EXPECT_NEAR(s->amplitude[100], 2.0, 2.0 * 1e-3);
  // The mean (1.5) is removed: what is left at DC is the sine's leakage from 100 bins away,
  // which the Hann sidelobes (falling as 1/k^3) hold below 1e-6 A.
  EXPECT_LT(s->amplitude[0], 2.0 * 1e-6);
  const auto off = analyzer.amplitude(sine(2.0, 100.5 * df, dt, n), dt, 1, &error);
  EXPECT_GT(std::max(off->amplitude[100], off->amplitude[101]), 0.84 * 2.0);
}

TEST(AmplitudeSpectrum, BadInputIsRefusedWithAReason) {
  SpectrumAnalyzer analyzer;
  std::string error;
  EXPECT_FALSE(analyzer.amplitude(std::vector<double>(4, 1.0), 0.002, 1, &error));
  EXPECT_NE(error.find("8"), std::string::npos);
  std::vector<double> x(64, 1.0);
  x[3] = NAN;
  EXPECT_FALSE(analyzer.amplitude(x, 0.002, 1, &error));
  EXPECT_FALSE(analyzer.amplitude(std::vector<double>(64, 1.0), 0.0, 1, &error));
}

// Without speed or position: the rotation frequency from the deflection spectrum within the
// issue's 0.2 % (at 500 Hz, 20 s, sigma 0.3 mm), and the harmonics fitted at it, marked
// source = spectrum. Ten seeds.
TEST(AmplitudeSpectrum, RotationFrequencyFromTheDeflectionSpectrumWithinPointTwoPercent) {
  const double f_rot = model::rotation_frequency_hz(testing::kPaperCruiseMPerS, testing::kPaperRadiusM);
  const auto profile = model::SpeedProfile::constant(testing::kPaperCruiseMPerS, 100);
  const std::vector<Harmonic> truth{{1, 1.0, 0.3}, {2, 4.53, -1.1}, {3, 0.6, 2.0}};
  SpectrumAnalyzer analyzer;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    HarmonicEstimator groove;
    testing::feed(nullptr, groove, profile, truth, 20.0, 0.3, seed);
    std::vector<double> e;
    for (const auto& s : groove.window().samples()) e.push_back(s.value);
    std::string error;
    const auto spectrum = analyzer.amplitude(e, 1 / testing::kDeflectionRateHz, 4, &error);
    ASSERT_TRUE(spectrum) << error;
    const SpectrumRotation rot = rotation_from_spectrum(*spectrum, {.min_hz = 0.1, .max_hz = 1.5});
    ASSERT_TRUE(rot.valid) << rot.reason;
    EXPECT_NEAR(rot.rotation_hz / f_rot, 1.0, 0.002) << "seed " << seed;
    EXPECT_EQ(rot.strongest_harmonic, 2);
    const HarmonicEstimate est = groove.estimate_at_rotation_hz(rot.rotation_hz);
    ASSERT_TRUE(est.valid) << est.reason;
    EXPECT_EQ(est.angle_source, RotationSource::kSpectrum);
    EXPECT_NEAR(est.harmonic(2)->amplitude_mm / 4.53, 1.0, 0.02);
  }
}

TEST(AmplitudeSpectrum, NoiseAloneGivesNoRotationFrequency) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> x(10000);
  for (double& v : x) v = noise(rng);
  SpectrumAnalyzer analyzer;
  const auto s = analyzer.amplitude(x, 0.002, 4, nullptr);
  ASSERT_TRUE(s);
  const SpectrumRotation rot = rotation_from_spectrum(*s);
  EXPECT_FALSE(rot.valid);
  EXPECT_FALSE(rot.reason.empty());
}

}  // namespace
}  // namespace catenary::estimate
