#include "catenary/model/spectrum_peak.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace catenary::model {
namespace {

TEST(SpectrumPeak, FindsASineBetweenBinsToATenthOfAPercent) {
  // 58 s at 1 kHz (the paper's cruise): bins of 1/(4 * 58) Hz after padding; the Gaussian
  // interpolation on a Hann peak is good to ~1e-3 of a bin, far inside 0.1 %.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.05);
  for (double f : {0.4, 1.337, 1.42, 2.85}) {
    std::vector<double> x;
    for (int i = 0; i < 58000; ++i) {
      x.push_back(std::sin(2 * std::numbers::pi * f * i * 1e-3 + 0.3) +
                  0.3 * std::sin(2 * std::numbers::pi * 0.21 * f * i * 1e-3) + noise(rng) + 5);
    }
    const auto peak = dominant_frequency_hz(x, 1e-3, 0.05);
    ASSERT_TRUE(peak);
    EXPECT_NEAR(*peak / f, 1.0, 1e-3) << "f = " << f;
  }
}

TEST(SpectrumPeak, ConstantOrTooShortSignalsHaveNoPeak) {
  EXPECT_FALSE(dominant_frequency_hz(std::vector<double>(100, 2.0), 1e-3));
  EXPECT_FALSE(dominant_frequency_hz({1, 2, 3}, 1e-3));
}

}  // namespace
}  // namespace catenary::model
