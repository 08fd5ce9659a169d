#include "catenary/model/spectrum_peak.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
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

// The definition the fast path must reproduce: the largest bin of the Hann-windowed record's
// DFT on the 4x padded grid, every bin summed directly, and the same parabola through the
// log magnitudes at its neighbours.
double reference_peak_hz(const std::vector<double>& x, double dt, double min_hz) {
  const size_t n = x.size();
  double mean = 0;
  for (double v : x) mean += v / double(n);
  size_t padded = 1;
  while (padded < 4 * n) padded <<= 1;
  std::vector<double> w(n);
  for (size_t i = 0; i < n; ++i)
    w[i] = (x[i] - mean) * (0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / double(n - 1)));
  std::vector<std::complex<long double>> turn(padded);  // e^{-2 pi i j / padded}
  for (size_t j = 0; j < padded; ++j)
    turn[j] = std::polar(1.0L, -2 * std::numbers::pi_v<long double> * (long double)j / (long double)padded);
  auto log_mag = [&](size_t m) {
    std::complex<long double> s = 0;
    for (size_t i = 0; i < n; ++i) s += (long double)w[i] * turn[(m * i) % padded];
    return 0.5 * std::log(double(std::norm(s)) + 1e-300);
  };
  const double df = 1.0 / (double(padded) * dt);
  const size_t first = std::max<size_t>(1, size_t(std::ceil(min_hz / df)));
  size_t best = 0;
  double best_log = -1e300;
  for (size_t m = first; m + 1 < padded / 2; ++m)
    if (const double l = log_mag(m); l > best_log) best_log = l, best = m;
  double offset = 0;
  if (best > first) {
    const double lm = log_mag(best - 1), lp = log_mag(best + 1), denom = lm - 2 * best_log + lp;
    if (denom < 0) offset = 0.5 * (lm - lp) / denom;
  }
  return (double(best) + offset) * df;
}

TEST(SpectrumPeak, IsThePaddedSpectrumsPeakSearchedOnlyWhereItCanBe) {
  // Records of several lengths (the coarse grid 1x to 2x the record), a dominant tone between
  // bins with others, noise and an offset; two tones of nearly equal height 1.5 record bins
  // apart (the largest bin may sit on either); a tone just above min_hz, where the search
  // starts mid-way between coarse bins; a tone half a coarse bin off, whose coarse bins are
  // below another tone's though its peak is higher. The fine bins are the same sums as the
  // reference's, so the frequencies agree to rounding: 1e-9 of a fine bin.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.2);
  struct Case {
    size_t n;
    std::vector<std::pair<double, double>> tones;  // (frequency in record bins, amplitude)
  };
  const std::vector<Case> cases = {
      {300, {{17.3, 1.0}, {41.8, 0.4}, {3.2, 0.3}}},
      {513, {{60.55, 1.0}, {62.05, 0.97}}},
      {1000, {{123.4, 1.0}, {250.7, 0.9}}},
      {777, {{4.6, 1.0}}},
      {640, {{2.1, 1.0}, {90.25, 0.5}}},
      // The coarse grid's largest bin on the lower tone, the higher one half a bin off it:
      // only the fine bins around a lesser coarse bin find it.
      {512, {{50.0, 1.0}, {80.5, 1.1}}},
  };
  const double dt = 0.01;
  for (const Case& c : cases) {
    std::vector<double> x(c.n);
    for (size_t i = 0; i < c.n; ++i) {
      x[i] = 3 + noise(rng);
      for (const auto& [bin, amp] : c.tones)
        x[i] += amp * std::sin(2 * std::numbers::pi * bin * double(i) / double(c.n) + 0.7 * bin);
    }
    // min_hz at 2 record bins: above the window's own spread of the removed mean.
    const double min_hz = 2.0 / (double(c.n) * dt);
    const auto fast = dominant_frequency_hz(x, dt, min_hz);
    ASSERT_TRUE(fast) << "n = " << c.n;
    size_t padded = 1;
    while (padded < 4 * c.n) padded <<= 1;
    const double fine_bin_hz = 1.0 / (double(padded) * dt);
    EXPECT_NEAR(*fast, reference_peak_hz(x, dt, min_hz), 1e-9 * fine_bin_hz) << "n = " << c.n;
  }
}

TEST(SpectrumPeak, ConstantOrTooShortSignalsHaveNoPeak) {
  EXPECT_FALSE(dominant_frequency_hz(std::vector<double>(100, 2.0), 1e-3));
  EXPECT_FALSE(dominant_frequency_hz({1, 2, 3}, 1e-3));
}

}  // namespace
}  // namespace catenary::model
