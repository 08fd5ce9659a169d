#include "catenary/model/spectrum_peak.h"

#include <unsupported/Eigen/FFT>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

namespace catenary::model {

std::optional<double> dominant_frequency_hz(const std::vector<double>& x, double dt,
                                            double min_hz) {
  const size_t n = x.size();
  if (n < 8 || !(dt > 0)) return std::nullopt;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / double(n);
  size_t padded = 1;
  while (padded < 4 * n) padded <<= 1;  // zero padding: 4x finer bins than the record
  // A trip's spectrum is tens of thousands of points and a prediction runs many trips: the
  // FFT plan (twiddles) and both buffers are kept per thread instead of being rebuilt, and
  // their pages faulted in, on every call. The result does not depend on them.
  thread_local Eigen::FFT<double> fft;
  thread_local std::vector<double> w;
  thread_local std::vector<std::complex<double>> spectrum;
  w.assign(padded, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double hann = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / double(n - 1));
    w[i] = (x[i] - mean) * hann;
  }
  fft.fwd(spectrum, w);
  const double df = 1.0 / (double(padded) * dt);
  const size_t first = std::max<size_t>(1, static_cast<size_t>(std::ceil(min_hz / df)));
  // The largest |X_k| by |X_k|^2 (no square root or hypot per bin: the spectrum is tens of
  // thousands of bins), log |X| = log(|X|^2)/2 at the three bins of the parabola.
  size_t best = 0;
  double best_norm = 0;
  for (size_t k = first; k + 1 < padded / 2; ++k) {
    const double norm = std::norm(spectrum[k]);
    if (norm > best_norm) {
      best_norm = norm;
      best = k;
    }
  }
  if (best == 0 || best_norm == 0) return std::nullopt;
  double offset = 0;
  if (best > first) {
    const double lm = 0.5 * std::log(std::norm(spectrum[best - 1]) + 1e-300);
    const double l0 = 0.5 * std::log(best_norm);
    const double lp = 0.5 * std::log(std::norm(spectrum[best + 1]) + 1e-300);
    const double denom = lm - 2 * l0 + lp;
    if (denom < 0) offset = 0.5 * (lm - lp) / denom;
  }
  return (double(best) + offset) * df;
}

}  // namespace catenary::model
