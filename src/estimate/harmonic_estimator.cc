#include "catenary/estimate/harmonic_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace catenary::estimate {

OptionProblems HarmonicOptions::problems() const {
  OptionProblems out;
  check_range(out, "window_s", window_s, 2, 600);
  if (harmonic_count < 1 || harmonic_count > 20) out.push_back({"harmonic_count", "expected an integer in [1, 20]"});
  check_range(out, "min_turns", min_turns, 0, 1e308, true);
  if (min_samples < std::size_t(2 * harmonic_count + 2)) out.push_back({"min_samples", "must exceed 2 H + 1"});
  if (!(robust_quantile >= 0 && robust_quantile < 0.5)) out.push_back({"robust_quantile", "expected a number in [0, 0.5)"});
  if (!(chunk_s > 0 && chunk_s <= window_s)) out.push_back({"chunk_s", "expected a number in (0, window_s]"});
  if (auto bad = rate.problem()) out.push_back({"rate", *bad});
  if (max_samples != 0 && max_samples < min_samples)
    out.push_back({"max_samples", "expected 0 (derived) or at least min_samples"});
  return out;
}

const Harmonic* HarmonicEstimate::harmonic(int n) const {
  if (n < 1 || std::size_t(n) > harmonics.size()) return nullptr;
  return &harmonics[std::size_t(n - 1)];
}

PushResult HarmonicEstimator::push(double t0, double dt, std::span<const double> e) {
  return window_.push(t0, dt, e);
}

DeflectionAmplitude robust_half_peak_to_peak(std::span<const double> v, double q) {
  std::vector<double> x(v.begin(), v.end());
  return robust_half_peak_to_peak_in_place(x, q);
}

DeflectionAmplitude robust_half_peak_to_peak_in_place(std::span<double> x, double q) {
  DeflectionAmplitude d;
  d.sample_count = x.size();
  if (x.size() < 8) {
    d.reason = "fewer than 8 samples";
    return d;
  }
  const auto rank = [&](double p) {
    return std::ptrdiff_t(std::lround(p * double(x.size() - 1)));
  };
  const auto lo = x.begin() + rank(q), hi = x.begin() + rank(1 - q);
  std::nth_element(x.begin(), lo, x.end());
  const double low = *lo;
  std::nth_element(lo, hi, x.end());  // everything past lo is >= low
  d.amplitude_mm = 0.5 * (*hi - low);
  d.valid = true;
  return d;
}

DeflectionAmplitude HarmonicEstimator::deflection_amplitude() const {
  std::vector<double> v;
  v.reserve(window_.samples().size());
  for (const auto& s : window_.samples()) v.push_back(s.value);
  return robust_half_peak_to_peak(v, options_.robust_quantile);
}

namespace {

constexpr int kMaxHarmonics = 20;  // HarmonicOptions::problem() allows 1..20
constexpr std::size_t kBatch = 64;  // samples per vectorised pass over the harmonic orders

}  // namespace

// Sums over some samples, y = e - e_ref, z = e^{i theta}:
//   n, sum y, sum y^2, Z_k = sum z^k (k = 1..2H), T_n = sum y z^n (n = 1..H).
// Kept as separate real and imaginary parts (no complex multiply, no NaN checks); on the
// heap so that a chunk moves for the price of a few pointers.
struct HarmonicEstimator::Sums {
  explicit Sums(int h = 0)
      : z_re(std::size_t(2 * h)), z_im(std::size_t(2 * h)), yz_re(std::size_t(h)), yz_im(std::size_t(h)) {}
  std::size_t n = 0;
  double y = 0, yy = 0;
  std::vector<double> z_re, z_im, yz_re, yz_im;
  void add(const Sums& o) {
    n += o.n, y += o.y, yy += o.yy;
    for (std::size_t k = 0; k < z_re.size(); ++k) z_re[k] += o.z_re[k], z_im[k] += o.z_im[k];
    for (std::size_t k = 0; k < yz_re.size(); ++k) yz_re[k] += o.yz_re[k], yz_im[k] += o.yz_im[k];
  }
};

struct HarmonicEstimator::Chunk {
  long key = 0;                      // floor(t / chunk_s)
  double t_first_s = 0, t_last_s = 0;
  double theta_first_rad = 0, theta_last_rad = 0;
  Sums sums;
  // The smallest (ascending) and largest (descending) values of the window's samples in
  // [t_first_s, t_last_s], as many as the quantiles needed when they were taken, for
  // `extremes_of` samples.
  std::vector<double> low, high;
  std::size_t extremes_of = 0;
};

namespace {

// e^{i delta} for |delta| <= kMaxBatchTurnRad by its Taylor series to delta^16 and delta^17:
// the first terms left out, 0.5^18/18! and 0.5^19/19!, are below 1e-21, far under the
// rounding of a double near 1. Plain element-wise loops: the compiler vectorises them.
constexpr double kMaxBatchTurnRad = 0.5;

void unit_phasors(const double* delta, double* cos_out, double* sin_out, std::size_t m) {
  for (std::size_t r = 0; r < m; ++r) {
    const double d = delta[r], d2 = d * d;
    double c = 1.0 / 20922789888000.0;  // 1/16!
    double s = 1.0 / 355687428096000.0; // 1/17!
    // Horner in d^2 from the highest term: coefficients (-1)^k / (2k)! and / (2k+1)!.
    c = 1.0 / 87178291200.0 - d2 * c, s = 1.0 / 1307674368000.0 - d2 * s;   // 14!, 15!
    c = 1.0 / 479001600.0 - d2 * c, s = 1.0 / 6227020800.0 - d2 * s;        // 12!, 13!
    c = 1.0 / 3628800.0 - d2 * c, s = 1.0 / 39916800.0 - d2 * s;            // 10!, 11!
    c = 1.0 / 40320.0 - d2 * c, s = 1.0 / 362880.0 - d2 * s;                // 8!, 9!
    c = 1.0 / 720.0 - d2 * c, s = 1.0 / 5040.0 - d2 * s;                    // 6!, 7!
    c = 1.0 / 24.0 - d2 * c, s = 1.0 / 120.0 - d2 * s;                      // 4!, 5!
    c = 0.5 - d2 * c, s = 1.0 / 6.0 - d2 * s;                               // 2!, 3!
    cos_out[r] = 1.0 - d2 * c;
    sin_out[r] = d * (1.0 - d2 * s);
  }
}

}  // namespace

// Adds samples to the chunk each falls in, in batches of at most kBatch samples of one chunk
// whose angles lie within kMaxBatchTurnRad of the batch's first: one sincos per batch, then
// z = e^{i theta_0} e^{i (theta - theta_0)} per sample from the series above, then z^k by
// repeated multiplication, k = 2..2H. The samples are taken kLanes at a time with one
// accumulator per lane and order (lanes past the batch's end carry z = 0, y = 0), so that
// every inner loop is a fixed-width element-wise loop the compiler vectorises.
void HarmonicEstimator::accumulate(std::span<const double> t, std::span<const double> e,
                                   std::span<const double> theta, double chunk_s,
                                   ChunkList& into, double e_ref) const {
  constexpr std::size_t kLanes = 8;
  const auto h = std::size_t(options_.harmonic_count);
  alignas(64) double delta[kBatch], c1[kBatch], s1[kBatch], y[kBatch];
  // Per order k and lane: sum Re z^k, Im z^k (k < 2H) and y Re z^k, y Im z^k (k < H).
  alignas(64) double zre[2 * kMaxHarmonics][kLanes], zim[2 * kMaxHarmonics][kLanes];
  alignas(64) double yre[kMaxHarmonics][kLanes], yim[kMaxHarmonics][kLanes];
  std::size_t i = 0;
  while (i < t.size()) {
    const long key = long(std::floor(t[i] / chunk_s));
    if (into.empty() || into.back().key != key) {
      Chunk c;
      c.key = key, c.t_first_s = t[i], c.theta_first_rad = theta[i];
      c.sums = Sums(int(h));
      into.push_back(std::move(c));
    }
    Chunk& c = into.back();
    const double theta0 = theta[i];
    std::size_t j = i + 1;
    while (j < t.size() && j - i < kBatch && std::abs(theta[j] - theta0) <= kMaxBatchTurnRad &&
           long(std::floor(t[j] / chunk_s)) == key)
      ++j;
    const std::size_t m = j - i, padded = (m + kLanes - 1) / kLanes * kLanes;
    for (std::size_t r = 0; r < m; ++r) delta[r] = theta[i + r] - theta0;
    unit_phasors(delta, c1, s1, m);
    const double cos0 = std::cos(theta0), sin0 = std::sin(theta0);
    double sum_y = 0, sum_yy = 0;
    for (std::size_t r = 0; r < m; ++r) {
      const double dc = c1[r], ds = s1[r];
      c1[r] = cos0 * dc - sin0 * ds;
      s1[r] = sin0 * dc + cos0 * ds;
      y[r] = e[i + r] - e_ref;
      sum_y += y[r], sum_yy += y[r] * y[r];
    }
    for (std::size_t r = m; r < padded; ++r) c1[r] = s1[r] = y[r] = 0;
    for (std::size_t k = 0; k < 2 * h; ++k)
      for (std::size_t l = 0; l < kLanes; ++l) zre[k][l] = zim[k][l] = 0;
    for (std::size_t k = 0; k < h; ++k)
      for (std::size_t l = 0; l < kLanes; ++l) yre[k][l] = yim[k][l] = 0;
    for (std::size_t r = 0; r < padded; r += kLanes) {
      alignas(64) double ar[kLanes], ai[kLanes], br[kLanes], bi[kLanes], yl[kLanes];
      for (std::size_t l = 0; l < kLanes; ++l) {
        ar[l] = br[l] = c1[r + l], ai[l] = bi[l] = s1[r + l], yl[l] = y[r + l];
      }
      for (std::size_t k = 0; k < 2 * h; ++k) {  // br + i bi = z^(k+1)
        for (std::size_t l = 0; l < kLanes; ++l) zre[k][l] += br[l], zim[k][l] += bi[l];
        if (k < h)
          for (std::size_t l = 0; l < kLanes; ++l) yre[k][l] += yl[l] * br[l], yim[k][l] += yl[l] * bi[l];
        for (std::size_t l = 0; l < kLanes; ++l) {
          const double nr = br[l] * ar[l] - bi[l] * ai[l];
          bi[l] = br[l] * ai[l] + bi[l] * ar[l];
          br[l] = nr;
        }
      }
    }
    Sums& s = c.sums;
    s.n += m, s.y += sum_y, s.yy += sum_yy;
    for (std::size_t k = 0; k < 2 * h; ++k)
      for (std::size_t l = 0; l < kLanes; ++l) s.z_re[k] += zre[k][l], s.z_im[k] += zim[k][l];
    for (std::size_t k = 0; k < h; ++k)
      for (std::size_t l = 0; l < kLanes; ++l) s.yz_re[k] += yre[k][l], s.yz_im[k] += yim[k][l];
    c.t_last_s = t[j - 1], c.theta_last_rad = theta[j - 1];
    i = j;
  }
}

// After Chunk's definition: the constructor destroys chunks_ when it throws, which needs
// Chunk complete (clang refuses it before; GCC happened to accept).
HarmonicEstimator::HarmonicEstimator(HarmonicOptions options)
    : options_(options),
      window_(options.window_s + options.chunk_s, options.rate,
              options.max_samples > 0 ? options.max_samples : options.rate.max_samples(options.window_s + options.chunk_s)) {
  assert(options_.harmonic_count >= 1 && options_.harmonic_count <= kMaxHarmonics);
}
HarmonicEstimator::~HarmonicEstimator() = default;
HarmonicEstimator::HarmonicEstimator(const HarmonicEstimator&) = default;
HarmonicEstimator::HarmonicEstimator(HarmonicEstimator&&) noexcept = default;
HarmonicEstimator& HarmonicEstimator::operator=(const HarmonicEstimator&) = default;
HarmonicEstimator& HarmonicEstimator::operator=(HarmonicEstimator&&) noexcept = default;

HarmonicEstimate HarmonicEstimator::estimate(const RotationTracker& rotation) {
  const auto since = rotation.continuous_since_s();
  if (since != stretch_start_s_) {  // a new stretch of angle: the old angles do not hold
    chunks_.clear();
    accumulated_to_s_.reset();
    stretch_start_s_ = since;
  }
  const auto& w = window_.samples();
  if (since && !w.empty()) {
    const double from = std::max(*since, accumulated_to_s_.value_or(-INFINITY));
    auto it = std::lower_bound(w.begin(), w.end(), from,
                               [](const TimedSample& s, double x) { return s.t_s < x; });
    if (accumulated_to_s_ && it != w.end() && it->t_s == *accumulated_to_s_) ++it;
    std::vector<double>& t = scratch_t_;
    std::vector<double>& e = scratch_e_;
    std::vector<double>& theta = scratch_theta_;
    t.clear(), e.clear();
    for (; it != w.end(); ++it) t.push_back(it->t_s), e.push_back(it->value);
    theta.resize(t.size());
    rotation.angles_rad(t, theta);
    // Angles are known up to the tracker's newest sample: the rest waits for the next call.
    // Samples older than the tracker's history (before the first known angle) never get one.
    const auto is_nan = [](double a) { return std::isnan(a); };
    const auto first = std::size_t(std::find_if_not(theta.begin(), theta.end(), is_nan) - theta.begin());
    const auto known = std::size_t(std::find_if(theta.begin() + std::ptrdiff_t(first), theta.end(), is_nan) -
                                   theta.begin()) - first;
    if (chunks_.empty() && known > 0) e_ref_mm_ = e[first];
    accumulate(std::span(t).subspan(first, known), std::span(e).subspan(first, known),
               std::span(theta).subspan(first, known), options_.chunk_s, chunks_, e_ref_mm_);
    if (known > 0) accumulated_to_s_ = t[first + known - 1];
  }
  // Chunks that start within the window of the newest accumulated sample.
  if (!chunks_.empty()) {
    const double oldest = chunks_.back().t_last_s - options_.window_s;
    const auto keep = std::find_if(chunks_.begin(), chunks_.end(),
                                   [&](const Chunk& c) { return c.t_first_s >= oldest; });
    chunks_.erase(chunks_.begin(), keep);
  }
  HarmonicEstimate r = solve(chunks_, e_ref_mm_, rotation.state().source);
  if (chunks_.empty()) {
    r.reason = since ? "no sample has a known rotation angle" : "no rotation angle (no speed or position)";
    return r;
  }
  // Half the robust peak-to-peak over the same samples.
  r.deflection = chunk_deflection();
  return r;
}

namespace {

// The keep smallest (ascending) and keep largest (descending) values of the samples
// [first, last), keep <= their count: the values copied once into `x`, then two selections
// (nth_element, linear on average whatever the order of the samples) and a sort of each
// selected end. The lists, as multisets sorted, do not depend on how they were selected.
template <typename It>
void extremes(It first, It last, std::size_t keep, std::vector<double>& x, std::vector<double>& low,
              std::vector<double>& high) {
  x.clear();
  for (auto it = first; it != last; ++it) x.push_back(it->value);
  const auto m = std::ptrdiff_t(x.size()), k = std::ptrdiff_t(keep);
  if (k < m) std::nth_element(x.begin(), x.begin() + k, x.end());
  low.assign(x.begin(), x.begin() + k);
  std::sort(low.begin(), low.end());                          // ascending
  if (k < m) std::nth_element(x.begin(), x.begin() + (m - k), x.end());
  high.assign(x.begin() + (m - k), x.end());
  std::sort(high.begin(), high.end(), std::greater<>());     // descending
}

// The rank-th (0-based) value of the union of sorted lists (ascending for sign = +1, the
// lists and the order negated for sign = -1), by a k-way merge whose next value is a plain
// arg-min over the lists' heads: with a few dozen lists a branch-free scan beats a heap.
template <typename Chunk>
double merged_rank(const std::vector<const Chunk*>& chunks, std::vector<double> Chunk::*list,
                   std::size_t rank, double sign, std::vector<double>& heads,
                   std::vector<std::size_t>& next) {
  const std::size_t n = chunks.size();
  const double inf = std::numeric_limits<double>::infinity();
  heads.assign(n, inf), next.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k)
    if (!(chunks[k]->*list).empty()) heads[k] = sign * (chunks[k]->*list)[0];
  // Padded to a multiple of 4 with +inf: the minimum is taken in four independent lanes.
  heads.resize((n + 3) / 4 * 4, inf);
  for (;;) {
    double m0 = inf, m1 = inf, m2 = inf, m3 = inf;
    for (std::size_t k = 0; k < heads.size(); k += 4) {
      m0 = std::min(m0, heads[k]), m1 = std::min(m1, heads[k + 1]);
      m2 = std::min(m2, heads[k + 2]), m3 = std::min(m3, heads[k + 3]);
    }
    const double least = std::min(std::min(m0, m1), std::min(m2, m3));
    if (rank-- == 0) return sign * least;
    std::size_t best = 0;
    while (heads[best] != least) ++best;
    const std::vector<double>& l = chunks[best]->*list;
    heads[best] = ++next[best] < l.size() ? sign * l[next[best]] : inf;
  }
}

}  // namespace

// (Q(1 - q) - Q(q)) / 2 of the window's samples of the fit's chunks, the same order
// statistics as robust_half_peak_to_peak_in_place, from each chunk's extreme values: the
// r-th smallest of all samples is the r-th smallest of the union of every chunk's r + 1
// smallest (and likewise from the top). A chunk's lists are taken again only when its
// sample count changed (the newest, still filling; the oldest, leaving the window) or more
// are needed; a publish then partitions one or two chunks' samples, not the whole window.
// The sample window keeps window_s + chunk_s, so that the oldest chunk of the fit is whole.
DeflectionAmplitude HarmonicEstimator::chunk_deflection() {
  const auto& w = window_.samples();
  const auto before = [](const TimedSample& s, double x) { return s.t_s < x; };
  const auto after = [](double x, const TimedSample& s) { return x < s.t_s; };
  // The window's samples of each chunk: all it summed, unless the window's front (time or
  // sample bound) has passed its first sample.
  const double front_s = w.empty() ? std::numeric_limits<double>::infinity() : w.front().t_s;
  const auto in_window = [&](const Chunk& c) {
    if (front_s <= c.t_first_s) return c.sums.n;
    return std::size_t(std::upper_bound(w.begin(), w.end(), c.t_last_s, after) -
                       std::lower_bound(w.begin(), w.end(), c.t_first_s, before));
  };
  std::size_t total = 0;
  for (const Chunk& c : chunks_) total += in_window(c);
  DeflectionAmplitude d;
  d.sample_count = total;
  if (total < 8) {
    d.reason = "fewer than 8 samples";
    return d;
  }
  const double q = options_.robust_quantile;
  const auto rank_lo = std::size_t(std::lround(q * double(total - 1)));
  const auto rank_hi = std::size_t(std::lround((1 - q) * double(total - 1)));
  const std::size_t need_low = rank_lo + 1, need_high = total - rank_hi;
  const std::size_t need = std::max(need_low, need_high);
  std::vector<const Chunk*>& lists = scratch_lists_;
  lists.clear();
  for (Chunk& c : chunks_) {
    const std::size_t m = in_window(c);
    if (m == 0) continue;
    if (c.extremes_of != m || c.low.size() < std::min(m, need_low) ||
        c.high.size() < std::min(m, need_high)) {
      // A quarter more than needed now, so a slowly growing window does not retake them.
      const std::size_t keep = std::min(m, need + need / 4 + 2);
      const auto first = std::lower_bound(w.begin(), w.end(), c.t_first_s, before);
      extremes(first, first + std::ptrdiff_t(m), keep, scratch_values_, c.low, c.high);
      c.extremes_of = m;
    }
    lists.push_back(&c);
  }
  std::vector<double>& heads = scratch_heads_;
  std::vector<std::size_t>& next = scratch_next_;
  const double low = merged_rank(lists, &Chunk::low, rank_lo, 1.0, heads, next);
  const double high = merged_rank(lists, &Chunk::high, total - 1 - rank_hi, -1.0, heads, next);
  d.amplitude_mm = 0.5 * (high - low);
  d.valid = true;
  return d;
}

HarmonicEstimate HarmonicEstimator::estimate_at_rotation_hz(double f) const {
  const auto& w = window_.samples();
  if (!(std::isfinite(f) && f > 0) || w.empty()) {
    HarmonicEstimate r;
    r.angle_source = RotationSource::kSpectrum;
    r.reason = w.empty() ? "no deflection samples" : "rotation frequency must be > 0 Hz";
    return r;
  }
  std::vector<double> t, e, theta;
  const double t_end = w.back().t_s;
  for (const auto& s : w) {
    t.push_back(s.t_s), e.push_back(s.value);
    theta.push_back(2 * std::numbers::pi * f * (s.t_s - t_end));
  }
  ChunkList whole;  // the window as one chunk
  const double e_ref = e[e.size() / 2];
  accumulate(t, e, theta, 1e300, whole, e_ref);
  HarmonicEstimate r = solve(whole, e_ref, RotationSource::kSpectrum);
  r.deflection = robust_half_peak_to_peak(e, options_.robust_quantile);
  return r;
}

// With the model.md convention a sin(n theta + phi) = a cos(phi) sin(n theta) + a sin(phi)
// cos(n theta): a_n = hypot(A_n, B_n), phi_n = atan2(B_n, A_n).
HarmonicEstimate HarmonicEstimator::solve(const ChunkList& chunks, double e_ref,
                                          RotationSource source) const {
  HarmonicEstimate r;
  r.angle_source = source;
  if (chunks.empty()) return r;
  const Eigen::Index p = 1 + 2 * options_.harmonic_count;
  const int h = options_.harmonic_count;
  Sums sum(h);
  for (const Chunk& c : chunks) sum.add(c.sums);
  r.sample_count = sum.n;
  r.t_start_s = chunks.front().t_first_s, r.t_end_s = chunks.back().t_last_s;
  r.turns = std::abs(chunks.back().theta_last_rad - chunks.front().theta_first_rad) / (2 * std::numbers::pi);
  if (r.t_end_s > r.t_start_s) r.rotation_hz = r.turns / (r.t_end_s - r.t_start_s);
  if (r.sample_count < options_.min_samples) {
    r.reason = "too few samples in the window";
    return r;
  }
  if (r.turns < options_.min_turns) {
    r.reason = "the window covers fewer revolutions than min_turns";
    return r;
  }
  // The normal equations X'X beta = X'y of the regressors [1, sin n theta, cos n theta],
  // from the power sums S_k = sum e^{i k theta} (S_0 = N, S_-k = conj S_k):
  //   sum sin n sin m = [Re S_{n-m} - Re S_{n+m}] / 2,  sum cos n cos m = [Re S_{n-m} + Re S_{n+m}] / 2,
  //   sum sin n cos m = [Im S_{n+m} + Im S_{n-m}] / 2.
  const auto re = [&](int k) { return k == 0 ? double(sum.n) : sum.z_re[std::size_t(std::abs(k) - 1)]; };
  const auto im = [&](int k) {
    return k == 0 ? 0.0 : (k > 0 ? 1.0 : -1.0) * sum.z_im[std::size_t(std::abs(k) - 1)];
  };
  // Stack storage up to H = 20 (41 x 41): no allocation per publish.
  using Normal = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2 * kMaxHarmonics + 1, 2 * kMaxHarmonics + 1>;
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMaxHarmonics + 1, 1>;
  Normal normal(p, p);
  Rhs atb(p);
  normal(0, 0) = double(sum.n);
  atb(0) = sum.y;
  for (int n = 1; n <= h; ++n) {
    const Eigen::Index sn = 2 * n - 1, cn = 2 * n;
    normal(sn, 0) = normal(0, sn) = im(n);
    normal(cn, 0) = normal(0, cn) = re(n);
    atb(sn) = sum.yz_im[std::size_t(n - 1)];
    atb(cn) = sum.yz_re[std::size_t(n - 1)];
    for (int m = 1; m <= h; ++m) {
      const Eigen::Index sm = 2 * m - 1, cm = 2 * m;
      normal(sn, sm) = 0.5 * (re(n - m) - re(n + m));
      normal(cn, cm) = 0.5 * (re(n - m) + re(n + m));
      normal(sn, cm) = normal(cm, sn) = 0.5 * (im(n + m) + im(n - m));
    }
  }
  const double yy = sum.yy;
  const Eigen::LDLT<Normal> ldlt(normal);
  const auto d = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-9 * d.maxCoeff())) {
    r.reason = "the angles in the window do not separate the harmonics (ill-conditioned fit)";
    return r;
  }
  const Rhs beta = ldlt.solve(atb);
  r.offset_mm = beta(0) + e_ref;
  for (int n = 1; n <= options_.harmonic_count; ++n) {
    const double a = beta(2 * n - 1), b = beta(2 * n);
    r.harmonics.push_back({n, std::hypot(a, b), std::atan2(b, a)});
  }
  // At the LS solution the residual sum of squares is y'y - beta' X'y.
  const double rss = std::max(0.0, yy - beta.dot(atb));
  r.residual_rms_mm = std::sqrt(rss / double(std::max<std::ptrdiff_t>(1, std::ptrdiff_t(r.sample_count) - p)));
  r.valid = true;
  return r;
}

}  // namespace catenary::estimate
