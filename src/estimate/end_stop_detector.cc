#include "catenary/estimate/end_stop_detector.h"

#include <algorithm>
#include <cmath>

namespace catenary::estimate {

OptionProblems EndStopOptions::problems() const {
  OptionProblems out;
  check_range(out, "window_s", window_s, 5, 3600);
  check_range(out, "min_common_movement", min_common_movement, 0, 1e308, true);
  check_range(out, "max_elasticity_deviation", max_elasticity_deviation, 0, 1e308, true);
  if (min_samples < 4) out.push_back({"min_samples", "expected an integer >= 4"});
  check_range(out, "max_snapshot_hz", max_snapshot_hz, 0, 1e308, true);
  check_range(out, "change_lag_s", change_lag_s, 0, window_s / 4, true);
  if (max_snapshots != 0 && max_snapshots < min_samples)
    out.push_back({"max_snapshots", "expected 0 (derived) or at least min_samples"});
  return out;
}

EndStopDetector::EndStopDetector(std::size_t count, EndStopOptions options)
    : count_(count), options_(options),
      max_snapshots_(options.max_snapshots > 0 ? options.max_snapshots
                                               : std::size_t(std::floor(options.window_s * options.max_snapshot_hz)) + 1) {}

std::optional<std::string> EndStopDetector::push(double t, std::span<const double> p) {
  if (p.size() != count_) return "snapshot has " + std::to_string(p.size()) + " pressures, expected " + std::to_string(count_);
  if (!std::isfinite(t)) return "snapshot time is not a finite number";
  if (!window_.empty() && !(t > window_.back().t_s)) return "snapshot time does not increase";
  if (!window_.empty() && t - window_.back().t_s < 0.5 / options_.max_snapshot_hz)
    return "snapshot follows the previous one by less than half of 1 / max_snapshot_hz";
  for (double v : p)
    if (!(std::isfinite(v) && v > 0)) return "a pressure is not a finite number > 0 MPa";
  window_.push_back({t, std::vector<double>(p.begin(), p.end())});
  while (window_.front().t_s < t - options_.window_s) window_.pop_front();
  while (window_.size() > max_snapshots_) window_.pop_front();
  return std::nullopt;
}

namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

// Pairs (i, j): snapshot i and the newest snapshot j at least lag_s before it, when that one
// is at most 3 lag_s before it (a longer gap is skipped, not bridged).
std::vector<std::pair<std::size_t, std::size_t>> lag_pairs(const std::vector<double>& t, double lag_s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t j = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    while (j + 1 < i && t[j + 1] <= t[i] - lag_s) ++j;
    const double d = t[i] - t[j];
    if (d >= lag_s && d <= 3 * lag_s) out.emplace_back(i, j);
  }
  return out;
}

// The changes v_i - v_j over the pairs, centred (their mean removed: a linear drift of the
// level is a constant change and must not count as following).
std::vector<double> centred_changes(const std::vector<double>& v,
                                    const std::vector<std::pair<std::size_t, std::size_t>>& pairs) {
  std::vector<double> d(pairs.size());
  for (std::size_t m = 0; m < pairs.size(); ++m) d[m] = v[pairs[m].first] - v[pairs[m].second];
  const double mean = d.empty() ? 0.0 : mean_of(d);
  for (double& x : d) x -= mean;
  return d;
}

}  // namespace

EqualisationEstimate EndStopDetector::evaluate() const {
  EqualisationEstimate r;
  r.sample_count = window_.size();
  r.cylinders.resize(count_);
  if (count_ < 3) {
    r.reason = "at least three cylinders are needed (each against two or more others)";
    return r;
  }
  if (window_.size() < options_.min_samples) {
    r.reason = "too few pressure snapshots in the window";
    return r;
  }
  const std::size_t n = window_.size();
  std::vector<double> t(n);
  std::vector<std::vector<double>> p(count_, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = window_[i].t_s - window_.back().t_s;
    for (std::size_t k = 0; k < count_; ++k) p[k][i] = window_[i].p[k];
  }
  // Shares b_k = p_k / mean p (equal areas assumed; offsets and areas cancel in elasticity).
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0;
    for (std::size_t k = 0; k < count_; ++k) s += p[k][i];
    for (std::size_t k = 0; k < count_; ++k) {
      const double b = p[k][i] * double(count_) / s;
      auto& c = r.cylinders[k];
      c.share_min = i == 0 ? b : std::min(c.share_min, b);
      c.share_max = i == 0 ? b : std::max(c.share_max, b);
    }
  }
  const auto pairs = lag_pairs(t, options_.change_lag_s);
  if (pairs.size() + 1 < options_.min_samples) {
    r.reason = "too few pressure snapshots change_lag_s apart in the window";
    return r;
  }
  std::vector<bool> excluded(count_, false);
  std::vector<std::vector<double>> changes(count_);
  for (std::size_t k = 0; k < count_; ++k) changes[k] = centred_changes(p[k], pairs);
  // Evaluate everyone against the non-excluded others; exclude the worst flagged one and
  // repeat while at least two references remain.
  for (;;) {
    std::size_t worst = count_;
    double worst_dev = 0;
    for (std::size_t k = 0; k < count_; ++k) {
      std::vector<double> ref(n, 0.0);
      std::size_t refs = 0;
      for (std::size_t j = 0; j < count_; ++j) {
        if (j == k || excluded[j]) continue;
        for (std::size_t i = 0; i < n; ++i) ref[i] += p[j][i];
        ++refs;
      }
      auto& c = r.cylinders[k];
      if (refs < 2) {
        c.decidable = false;
        continue;
      }
      for (double& v : ref) v /= double(refs);
      const std::vector<double> x = centred_changes(ref, pairs);
      const std::vector<double>& y = changes[k];
      double sxx = 0, sxy = 0, syy = 0;
      for (std::size_t m = 0; m < x.size(); ++m) sxx += x[m] * x[m], sxy += x[m] * y[m], syy += y[m] * y[m];
      const double mean_ref = mean_of(ref), mean_p = mean_of(p[k]);
      c.common_movement = std::sqrt(sxx / double(x.size())) / mean_ref;
      c.decidable = c.common_movement >= options_.min_common_movement;
      c.elasticity = sxx > 0 ? sxy / sxx * mean_ref / mean_p : 0.0;
      c.correlation = sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
      // One-sided: a piston on its stop no longer follows the common movement (elasticity
      // towards 0). An elasticity above 1 is a share fluctuating on top of it, which a
      // failing equilibrator shows on the healthy cylinders too: not an end stop.
      const double dev = 1 - c.elasticity;
      c.stopped_equalising = c.decidable && dev > options_.max_elasticity_deviation;
      if (c.stopped_equalising && !excluded[k] && dev > worst_dev) worst = k, worst_dev = dev;
    }
    if (worst == count_) break;
    excluded[worst] = true;
  }
  // The excluded ones keep their flag from the pass that excluded them (re-evaluated above
  // against the remaining references, which only sharpens it).
  r.valid = std::any_of(r.cylinders.begin(), r.cylinders.end(), [](auto& c) { return c.decidable; });
  if (!r.valid) r.reason = "no common movement of the pressures in the window (not decidable)";
  return r;
}

}  // namespace catenary::estimate
