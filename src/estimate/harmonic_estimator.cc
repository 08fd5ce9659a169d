#include "catenary/estimate/harmonic_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace catenary::estimate {

OptionProblems HarmonicOptions::problems() const {
  OptionProblems out;
  check_range(out, "window_s", window_s, 2, 600);
  if (harmonic_count < 1 || harmonic_count > 20) out.push_back({"harmonic_count", "expected an integer in [1, 20]"});
  check_range(out, "min_turns", min_turns, 0, 1e308, true);
  if (min_samples < std::size_t(2 * harmonic_count + 2)) out.push_back({"min_samples", "must exceed 2 H + 1"});
  if (!(robust_quantile >= 0 && robust_quantile < 0.5)) out.push_back({"robust_quantile", "expected a number in [0, 0.5)"});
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

struct HarmonicEstimator::Normal {
  Eigen::MatrixXd ata;  // X'X, lower triangle
  Eigen::VectorXd atb;  // X'y
  double yy = 0;        // y'y
  std::size_t n = 0;
};

struct HarmonicEstimator::Chunk {
  long key = 0;                      // floor(t / chunk_s)
  double t_first_s = 0, t_last_s = 0;
  double theta_first_rad = 0, theta_last_rad = 0;
  Normal sums;
};

// Regressors of e = c0 + sum_n (A_n sin n theta + B_n cos n theta), added in blocks of rows
// (a rank-k update per block) to the chunk each sample falls in.
void HarmonicEstimator::accumulate(std::span<const double> t, std::span<const double> e,
                                   std::span<const double> theta, double chunk_s,
                                   std::vector<Chunk>& into, double e_ref) const {
  const int h = options_.harmonic_count;
  const Eigen::Index p = 1 + 2 * h;
  constexpr Eigen::Index kBlock = 256;
  Eigen::MatrixXd x(kBlock, p);
  Eigen::VectorXd y(kBlock);
  Eigen::Index row = 0;
  auto flush = [&] {
    if (row == 0) return;
    Normal& s = into.back().sums;
    const auto xb = x.topRows(row);
    s.ata.selfadjointView<Eigen::Lower>().rankUpdate(xb.transpose());
    s.atb.noalias() += xb.transpose() * y.head(row);
    row = 0;
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    const long key = long(std::floor(t[i] / chunk_s));
    if (into.empty() || into.back().key != key) {
      flush();
      Chunk c;
      c.key = key, c.t_first_s = t[i], c.theta_first_rad = theta[i];
      c.sums.ata = Eigen::MatrixXd::Zero(p, p);
      c.sums.atb = Eigen::VectorXd::Zero(p);
      into.push_back(std::move(c));
    }
    Chunk& c = into.back();
    c.t_last_s = t[i], c.theta_last_rad = theta[i];
    const std::complex<double> z1(std::cos(theta[i]), std::sin(theta[i]));
    std::complex<double> z = z1;  // e^{i n theta} by repeated multiplication
    x(row, 0) = 1.0;
    for (int n = 1; n <= h; ++n) {
      x(row, 2 * n - 1) = z.imag();
      x(row, 2 * n) = z.real();
      z *= z1;
    }
    y(row) = e[i] - e_ref;
    c.sums.yy += y(row) * y(row);
    ++c.sums.n;
    if (++row == kBlock) flush();
  }
  flush();
}

// After Chunk's definition: the constructor destroys chunks_ when it throws, which needs
// Chunk complete (clang refuses it before; GCC happened to accept).
HarmonicEstimator::HarmonicEstimator(HarmonicOptions options)
    : options_(options), window_(options.window_s) {}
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
    if (chunks_.empty()) e_ref_mm_ = it != w.end() ? it->value : 0.0;
    std::vector<double>& t = scratch_t_;
    std::vector<double>& e = scratch_e_;
    std::vector<double>& theta = scratch_theta_;
    t.clear(), e.clear();
    for (; it != w.end(); ++it) t.push_back(it->t_s), e.push_back(it->value);
    theta.resize(t.size());
    rotation.angles_rad(t, theta);
    // Angles are known up to the tracker's newest sample: the rest waits for the next call.
    const auto known = std::size_t(std::find_if(theta.begin(), theta.end(),
                                                [](double a) { return std::isnan(a); }) - theta.begin());
    accumulate(std::span(t).first(known), std::span(e).first(known), std::span(theta).first(known),
               options_.chunk_s, chunks_, e_ref_mm_);
    if (known > 0) accumulated_to_s_ = t[known - 1];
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
  auto first = std::lower_bound(w.begin(), w.end(), r.t_start_s,
                                [](const TimedSample& s, double x) { return s.t_s < x; });
  std::vector<double>& v = scratch_e_;
  v.clear();
  for (; first != w.end() && first->t_s <= r.t_end_s; ++first) v.push_back(first->value);
  r.deflection = robust_half_peak_to_peak_in_place(v, options_.robust_quantile);
  return r;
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
  std::vector<Chunk> whole;  // the window as one chunk
  const double e_ref = e[e.size() / 2];
  accumulate(t, e, theta, 1e300, whole, e_ref);
  HarmonicEstimate r = solve(whole, e_ref, RotationSource::kSpectrum);
  r.deflection = robust_half_peak_to_peak(e, options_.robust_quantile);
  return r;
}

// With the model.md convention a sin(n theta + phi) = a cos(phi) sin(n theta) + a sin(phi)
// cos(n theta): a_n = hypot(A_n, B_n), phi_n = atan2(B_n, A_n).
HarmonicEstimate HarmonicEstimator::solve(const std::vector<Chunk>& chunks, double e_ref,
                                          RotationSource source) const {
  HarmonicEstimate r;
  r.angle_source = source;
  if (chunks.empty()) return r;
  const Eigen::Index p = 1 + 2 * options_.harmonic_count;
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(p);
  double yy = 0;
  for (const Chunk& c : chunks) ata += c.sums.ata, atb += c.sums.atb, yy += c.sums.yy, r.sample_count += c.sums.n;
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
  const Eigen::MatrixXd normal = ata.selfadjointView<Eigen::Lower>();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
  const auto d = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-9 * d.maxCoeff())) {
    r.reason = "the angles in the window do not separate the harmonics (ill-conditioned fit)";
    return r;
  }
  const Eigen::VectorXd beta = ldlt.solve(atb);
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
