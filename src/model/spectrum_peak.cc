#include "catenary/model/spectrum_peak.h"

#include <unsupported/Eigen/FFT>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

namespace catenary::model {

namespace {

using std::numbers::pi;

// A record of n samples, Hann-windowed: a tone's peak keeps 0.85 of its height half a record
// bin away, and the coarse bins are no wider than the record's. So the coarse bin nearest
// the largest peak holds at least 0.85 of it, and the fine bins within half a coarse bin of
// it (two fine bins each side) hold the peak. Those are searched around every coarse bin at
// this share of the largest coarse magnitude or more (a margin below 0.85 for the skirts of
// other peaks).
constexpr double kCandidateShare = 0.8;
constexpr size_t kFineReach = 2;  // fine bins each side of a candidate's 4k
// The powers z^i of each bin's rotation are restarted from an exact sine and cosine every
// this many samples: the recurrence gains about one rounding (1e-16) per step.
constexpr size_t kReseedSamples = 256;

// X_m = sum_{i < n} w_i e^{-2 pi i m i / padded} at the given bins (ascending), |X_m|^2 out:
// the fine grid's DFT at a few bins, without the FFT of the whole padded record.
void fine_norms(const std::vector<double>& w, size_t padded, const std::vector<size_t>& bins,
                std::vector<double>* norms) {
  constexpr size_t kBlock = 8;  // bins per pass: the inner loop runs over them (vectorised)
  norms->assign(bins.size(), 0.0);
  const size_t n = w.size();
  for (size_t b0 = 0; b0 < bins.size(); b0 += kBlock) {
    const size_t count = std::min(kBlock, bins.size() - b0);
    std::array<double, kBlock> zr{}, zi{}, rr{}, ri{}, sr{}, si{};
    for (size_t b = 0; b < count; ++b) {
      const double step = -2 * pi * double(bins[b0 + b]) / double(padded);
      rr[b] = std::cos(step);
      ri[b] = std::sin(step);
    }
    for (size_t i0 = 0; i0 < n; i0 += kReseedSamples) {
      for (size_t b = 0; b < count; ++b) {
        // The angle of z^i0 from the integer m i0 mod padded: exact however long the record.
        const size_t turn = (bins[b0 + b] * i0) % padded;
        const double angle = -2 * pi * double(turn) / double(padded);
        zr[b] = std::cos(angle);
        zi[b] = std::sin(angle);
      }
      const size_t end = std::min(n, i0 + kReseedSamples);
      for (size_t i = i0; i < end; ++i) {
        const double wi = w[i];
        for (size_t b = 0; b < kBlock; ++b) {
          sr[b] += wi * zr[b];
          si[b] += wi * zi[b];
          const double r = zr[b] * rr[b] - zi[b] * ri[b];
          zi[b] = zr[b] * ri[b] + zi[b] * rr[b];
          zr[b] = r;
        }
      }
    }
    for (size_t b = 0; b < count; ++b) (*norms)[b0 + b] = sr[b] * sr[b] + si[b] * si[b];
  }
}

}  // namespace

std::optional<double> dominant_frequency_hz(const std::vector<double>& x, double dt,
                                            double min_hz) {
  const size_t n = x.size();
  if (n < 8 || !(dt > 0)) return std::nullopt;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / double(n);
  // The fine grid is the DFT of the record zero-padded to padded >= 4n points (bins 4x
  // finer than the record's); the coarse grid, padded / 4 >= n points, holds every 4th of its
  // bins exactly (X_coarse[k] = X_fine[4k]). A trip's record is thousands of samples: the
  // coarse FFT (a quarter of the padded one's length) finds the peak's neighbourhood and the
  // few fine bins there are summed directly: the same answer for about half the time.
  size_t coarse = 1;
  while (coarse < n) coarse <<= 1;
  const size_t padded = 4 * coarse;
  // The plan (twiddles) and the buffers are kept per thread: a prediction takes many
  // spectra. The result does not depend on them.
  thread_local Eigen::FFT<double> fft;
  thread_local std::vector<double> w, hann, coarse_in;
  thread_local std::vector<std::complex<double>> spectrum;
  if (hann.size() != n) {  // the records of one plan's trips have one length
    hann.resize(n);
    for (size_t i = 0; i < n; ++i) hann[i] = 0.5 - 0.5 * std::cos(2 * pi * double(i) / double(n - 1));
  }
  w.resize(n);
  for (size_t i = 0; i < n; ++i) w[i] = (x[i] - mean) * hann[i];
  coarse_in.assign(coarse, 0.0);
  std::copy(w.begin(), w.end(), coarse_in.begin());
  fft.fwd(spectrum, coarse_in);

  const double df = 1.0 / (double(padded) * dt);
  // The fine bins searched: first .. last (the Nyquist bin and the one below it excluded).
  const size_t first = std::max<size_t>(1, static_cast<size_t>(std::ceil(min_hz / df)));
  if (padded / 2 < 2 || first > padded / 2 - 2) return std::nullopt;
  const size_t last = padded / 2 - 2;
  // Coarse bins whose neighbourhood (4k - 2 .. 4k + 2) meets first .. last.
  const size_t k_lo = first / 4, k_hi = std::min(coarse / 2, (last + kFineReach) / 4);
  double coarse_max = 0;
  for (size_t k = k_lo; k <= k_hi; ++k) coarse_max = std::max(coarse_max, std::norm(spectrum[k]));
  if (coarse_max == 0) return std::nullopt;
  const double share2 = kCandidateShare * kCandidateShare;
  std::vector<size_t> bins;
  for (size_t k = k_lo; k <= k_hi; ++k) {
    if (std::norm(spectrum[k]) < share2 * coarse_max) continue;
    const size_t from = std::max(first, 4 * k >= kFineReach ? 4 * k - kFineReach : 0);
    const size_t to = std::min(last, 4 * k + kFineReach);
    for (size_t m = std::max(from, bins.empty() ? 0 : bins.back() + 1); m <= to; ++m) bins.push_back(m);
  }
  std::vector<double> norms;
  fine_norms(w, padded, bins, &norms);
  // The largest |X_m|^2 (the lowest bin on a tie), compared squared: no square root per bin.
  size_t at = 0;
  double best_norm = 0;
  for (size_t i = 0; i < bins.size(); ++i)
    if (norms[i] > best_norm) {
      best_norm = norms[i];
      at = i;
    }
  if (best_norm == 0) return std::nullopt;
  const size_t best = bins[at];
  // The parabola through log |X| = log(|X|^2)/2 at best - 1, best, best + 1 (the
  // neighbours summed now when they were not searched).
  double offset = 0;
  if (best > first) {
    double below = 0, above = 0;
    const bool have_below = at > 0 && bins[at - 1] == best - 1;
    const bool have_above = at + 1 < bins.size() && bins[at + 1] == best + 1;
    if (have_below) below = norms[at - 1];
    if (have_above) above = norms[at + 1];
    if (!have_below || !have_above) {
      std::vector<size_t> missing;
      if (!have_below) missing.push_back(best - 1);
      if (!have_above) missing.push_back(best + 1);
      std::vector<double> more;
      fine_norms(w, padded, missing, &more);
      if (!have_below) below = more.front();
      if (!have_above) above = more.back();
    }
    const double lm = 0.5 * std::log(below + 1e-300);
    const double l0 = 0.5 * std::log(best_norm);
    const double lp = 0.5 * std::log(above + 1e-300);
    const double denom = lm - 2 * l0 + lp;
    if (denom < 0) offset = 0.5 * (lm - lp) / denom;
  }
  return (double(best) + offset) * df;
}

}  // namespace catenary::model
