// The peak of |y| from uniform samples (private to the model library).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "catenary/model/cruise_response.h"

namespace catenary::model {

// Samples per period of the fastest component. A sampled sinusoid's largest sample lies
// within 1 - cos(pi/16) = 1.9 % below its peak, so every local maximum within twice that of
// the largest sample may hold the peak.
inline constexpr double kSamplesPerPeriod = 16;
inline constexpr double kPeakCandidateWindow = 2 * (1 - 0.98078528040323043);  // 2 (1 - cos(pi/16))
inline constexpr long kMaxPeakSamples = 20'000'000;

// The parabola through (i-1, i, i+1) of |y| at a local maximum i: the vertex's offset in
// samples (within +-1/2) and value.
inline void parabola_vertex(double fm, double f0, double fp, double* offset, double* value) {
  const double denom = fm - 2 * f0 + fp;
  *offset = 0;
  *value = f0;
  if (!(denom < 0)) return;
  const double d = std::clamp(0.5 * (fm - fp) / denom, -0.5, 0.5);
  *offset = d;
  *value = f0 - 0.25 * (fm - fp) * d;
}

// The peak of |y| over samples y_i = y(t0 + i dt): every near-top local maximum (and both
// ends) refined by its parabola; then, when `exact` gives y(t) with y' and y'' (a callable
// double(double t, double* y1, double* y2)), the best one by up to three Newton steps on
// y' = 0 within one sample of it. Never below the largest sample.
// `slack_m` widens the window of candidates (for components the sampling does not resolve);
// the kNewtonCandidates best candidates by their parabola get the Newton steps.
inline constexpr int kNewtonCandidates = 2;
// block_max (optional): the largest |y| of each block of `block` samples, known from the
// sampling, so that only blocks that reach the window are searched.
template <class Exact>
Peak refine_peak(const std::vector<double>& y, double dt, Exact exact, double t0 = 0,
                 bool use_exact = true, double slack_m = 0, const std::vector<double>* block_max = nullptr,
                 long block = 0) {
  const long n = static_cast<long>(y.size());
  Peak best;
  if (n == 0) return best;
  // The largest sample, then the local maxima of |y| above the floor.
  double top = 0;
  long top_i = 0;
  if (block_max) {
    const long blocks = long(block_max->size());
    long top_b = 0;
    for (long b = 0; b < blocks; ++b)
      if ((*block_max)[size_t(b)] > top) top = (*block_max)[size_t(b)], top_b = b;
    top = -1;
    for (long i = top_b * block; i < std::min(n, (top_b + 1) * block); ++i)
      if (std::abs(y[size_t(i)]) > top) top = std::abs(y[size_t(i)]), top_i = i;
  } else {
    const Eigen::Map<const Eigen::ArrayXd> ya(y.data(), n);
    Eigen::Index top_at = 0;
    top = ya.abs().maxCoeff(&top_at);
    top_i = long(top_at);
  }
  best = {top, t0 + double(top_i) * dt};
  const double floor = (1 - kPeakCandidateWindow) * top - 2 * slack_m;
  // Candidates: (parabola value, time), best kNewtonCandidates kept.
  std::pair<double, double> cand[kNewtonCandidates];
  int cands = 0;
  auto offer = [&](double value, double t) {
    if (cands < kNewtonCandidates) {
      cand[cands++] = {value, t};
    } else {
      int worst = 0;
      for (int c = 1; c < cands; ++c)
        if (cand[c].first < cand[worst].first) worst = c;
      if (value <= cand[worst].first) return;
      cand[worst] = {value, t};
    }
  };
  if (top_i == 0 || top_i == n - 1) offer(top, best.time_s);  // at an end: no parabola
  for (long i = 1; i + 1 < n; ++i) {
    if (block_max && (*block_max)[size_t(i / block)] < floor) {
      i = (i / block + 1) * block - 1;  // the next block
      continue;
    }
    const double f0 = std::abs(y[size_t(i)]);
    if (f0 < floor) continue;
    const double fm = std::abs(y[size_t(i - 1)]), fp = std::abs(y[size_t(i + 1)]);
    if (f0 < fm || f0 < fp) continue;
    // The three on one side of zero, else the sample itself.
    const bool same = (y[size_t(i - 1)] > 0) == (y[size_t(i)] > 0) && (y[size_t(i + 1)] > 0) == (y[size_t(i)] > 0);
    double offset = 0, value = f0;
    if (same) parabola_vertex(fm, f0, fp, &offset, &value);
    offer(value, t0 + (double(i) + offset) * dt);
  }
  if (!use_exact) {
    for (int c = 0; c < cands; ++c)
      if (cand[c].first > best.value_m) best = {cand[c].first, cand[c].second};
    return best;
  }
  const double t_end = t0 + double(n - 1) * dt;
  for (int c = 0; c < cands; ++c) {
    const double lo = std::max(t0, cand[c].second - dt), hi = std::min(t_end, cand[c].second + dt);
    double t = cand[c].second;
    for (int iter = 0; iter < 2; ++iter) {  // from the parabola's vertex, two steps suffice
      double d1 = 0, d2 = 0;
      exact(t, &d1, &d2);
      if (d2 == 0 || !std::isfinite(d1 / d2)) break;
      const double next = std::clamp(t - d1 / d2, lo, hi);
      if (next == t) break;
      t = next;
    }
    const double v = std::abs(exact(t, nullptr, nullptr));
    if (v > best.value_m) best = {v, t};
  }
  return best;
}

inline Peak refine_peak(const std::vector<double>& y, double dt, double t0 = 0) {
  return refine_peak(y, dt, [](double, double*, double*) { return 0.0; }, t0, false);
}

}  // namespace catenary::model
