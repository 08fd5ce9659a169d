// The groove-harmonic fit as it was before the per-sample sums (kept as the reference the
// tests compare against and the baseline bench_estimators measures in the same run): each
// sample's full row [1, sin n theta, cos n theta] enters an (2H+1)^2 rank update per chunk,
// and the deflection quantiles are taken over a copy of the whole window at every publish.
// Paper Eq. (6): e(theta) = e0 + sum_n a_n sin(n theta + phi_n).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/sample_window.h"

namespace catenary::testing {

class ReferenceHarmonicFit {
 public:
  // window_span_s: how long the sample window is (0: window_s, as it was). resum_each_publish:
  // start the sums afresh at every estimate(), which is what the fit did once the tracker's
  // history was full (its stretch start slid with the history, so every publish looked like
  // a new stretch): the whole window summed again, a batch fit.
  explicit ReferenceHarmonicFit(estimate::HarmonicOptions options = {}, double window_span_s = 0,
                                bool resum_each_publish = false)
      : options_(options), window_(window_span_s > 0 ? window_span_s : options.window_s, options.rate),
        resum_each_publish_(resum_each_publish) {}

  estimate::PushResult push(double t0_s, double dt_s, std::span<const double> e_mm) {
    return window_.push(t0_s, dt_s, e_mm);
  }
  const estimate::SampleWindow& window() const { return window_; }

  estimate::HarmonicEstimate estimate(const estimate::RotationTracker& rotation) {
    using estimate::TimedSample;
    const auto since = rotation.continuous_since_s();
    if (since != stretch_start_s_ || resum_each_publish_) {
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
      t_.clear(), e_.clear();
      for (; it != w.end(); ++it) t_.push_back(it->t_s), e_.push_back(it->value);
      theta_.resize(t_.size());
      rotation.angles_rad(t_, theta_);
      const auto known = std::size_t(
          std::find_if(theta_.begin(), theta_.end(), [](double a) { return std::isnan(a); }) - theta_.begin());
      accumulate(std::span(t_).first(known), std::span(e_).first(known), std::span(theta_).first(known));
      if (known > 0) accumulated_to_s_ = t_[known - 1];
    }
    if (!chunks_.empty()) {
      const double oldest = chunks_.back().t_last_s - options_.window_s;
      const auto keep = std::find_if(chunks_.begin(), chunks_.end(),
                                     [&](const Chunk& c) { return c.t_first_s >= oldest; });
      chunks_.erase(chunks_.begin(), keep);
    }
    estimate::HarmonicEstimate r = solve(rotation.state().source);
    if (chunks_.empty()) {
      r.reason = "no sample has a known rotation angle";
      return r;
    }
    auto first = std::lower_bound(w.begin(), w.end(), r.t_start_s,
                                  [](const TimedSample& s, double x) { return s.t_s < x; });
    e_.clear();
    for (; first != w.end() && first->t_s <= r.t_end_s; ++first) e_.push_back(first->value);
    r.deflection = estimate::robust_half_peak_to_peak_in_place(e_, options_.robust_quantile);
    return r;
  }

 private:
  struct Chunk {
    long key = 0;
    double t_first_s = 0, t_last_s = 0, theta_first_rad = 0, theta_last_rad = 0;
    Eigen::MatrixXd ata;  // X'X, lower triangle
    Eigen::VectorXd atb;  // X'y
    double yy = 0;
    std::size_t n = 0;
  };

  void accumulate(std::span<const double> t, std::span<const double> e, std::span<const double> theta) {
    const int h = options_.harmonic_count;
    const Eigen::Index p = 1 + 2 * h;
    constexpr Eigen::Index kBlock = 256;
    Eigen::MatrixXd x(kBlock, p);
    Eigen::VectorXd y(kBlock);
    Eigen::Index row = 0;
    auto flush = [&] {
      if (row == 0) return;
      Chunk& c = chunks_.back();
      const auto xb = x.topRows(row);
      c.ata.selfadjointView<Eigen::Lower>().rankUpdate(xb.transpose());
      c.atb.noalias() += xb.transpose() * y.head(row);
      row = 0;
    };
    for (std::size_t i = 0; i < t.size(); ++i) {
      const long key = long(std::floor(t[i] / options_.chunk_s));
      if (chunks_.empty() || chunks_.back().key != key) {
        flush();
        Chunk c;
        c.key = key, c.t_first_s = t[i], c.theta_first_rad = theta[i];
        c.ata = Eigen::MatrixXd::Zero(p, p);
        c.atb = Eigen::VectorXd::Zero(p);
        chunks_.push_back(std::move(c));
      }
      Chunk& c = chunks_.back();
      c.t_last_s = t[i], c.theta_last_rad = theta[i];
      const std::complex<double> z1(std::cos(theta[i]), std::sin(theta[i]));
      std::complex<double> z = z1;
      x(row, 0) = 1.0;
      for (int n = 1; n <= h; ++n) {
        x(row, 2 * n - 1) = z.imag();
        x(row, 2 * n) = z.real();
        z *= z1;
      }
      y(row) = e[i] - e_ref_mm_;
      c.yy += y(row) * y(row);
      ++c.n;
      if (++row == kBlock) flush();
    }
    flush();
  }

  estimate::HarmonicEstimate solve(estimate::RotationSource source) const {
    estimate::HarmonicEstimate r;
    r.angle_source = source;
    if (chunks_.empty()) return r;
    const Eigen::Index p = 1 + 2 * options_.harmonic_count;
    Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(p, p);
    Eigen::VectorXd atb = Eigen::VectorXd::Zero(p);
    double yy = 0;
    for (const Chunk& c : chunks_) ata += c.ata, atb += c.atb, yy += c.yy, r.sample_count += c.n;
    r.t_start_s = chunks_.front().t_first_s, r.t_end_s = chunks_.back().t_last_s;
    r.turns = std::abs(chunks_.back().theta_last_rad - chunks_.front().theta_first_rad) / (2 * std::numbers::pi);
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
      r.reason = "ill-conditioned fit";
      return r;
    }
    const Eigen::VectorXd beta = ldlt.solve(atb);
    r.offset_mm = beta(0) + e_ref_mm_;
    for (int n = 1; n <= options_.harmonic_count; ++n) {
      const double a = beta(2 * n - 1), b = beta(2 * n);
      r.harmonics.push_back({n, std::hypot(a, b), std::atan2(b, a)});
    }
    const double rss = std::max(0.0, yy - beta.dot(atb));
    r.residual_rms_mm =
        std::sqrt(rss / double(std::max<std::ptrdiff_t>(1, std::ptrdiff_t(r.sample_count) - p)));
    r.valid = true;
    return r;
  }

  estimate::HarmonicOptions options_;
  estimate::SampleWindow window_;
  std::vector<Chunk> chunks_;
  std::optional<double> stretch_start_s_, accumulated_to_s_;
  double e_ref_mm_ = 0;
  std::vector<double> t_, e_, theta_;
  bool resum_each_publish_ = false;
};

}  // namespace catenary::testing
