#include "catenary/estimate/tension_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace catenary::estimate {

double tension_from_pressure_n(const CylinderConfig& c, double pressure_mpa) {
  return pressure_mpa * 1e6 * c.effective_area_m2 + c.offset_n;
}

OptionProblems TensionOptions::problems() const {
  OptionProblems out;
  if (cylinders.size() < 2) out.push_back({"cylinders", "at least two cylinders are needed"});
  for (std::size_t k = 0; k < cylinders.size(); ++k) {
    // Fields of cylinder k are named "cylinders/<k-1>/<field>".
    const std::string at = "cylinders/" + std::to_string(k) + "/";
    check_range(out, (at + "effective_area_m2").c_str(), cylinders[k].effective_area_m2, 0, 1e308, true);
    check_finite(out, (at + "offset_n").c_str(), cylinders[k].offset_n);
  }
  check_range(out, "smoothing_time_constant_s", smoothing_time_constant_s, 0, 600);
  check_range(out, "band_window_s", band_window_s, 1, 3600);
  check_range(out, "band_record_interval_s", band_record_interval_s, 0, 1e308);
  check_range(out, "max_sample_age_s", max_sample_age_s, 0, 1e308, true);
  if (auto bad = rate.problem()) out.push_back({"rate", *bad});
  return out;
}

namespace {

// Band entries are recorded at most once per band_record_interval_s, and at most once per
// pressure sample of any cylinder.
std::size_t derived_band_entries(const TensionOptions& o) {
  if (o.max_band_entries > 0) return o.max_band_entries;
  const double fastest_s = 1 / (double(std::max<std::size_t>(1, o.cylinders.size())) * o.rate.max_hz);
  return std::size_t(o.band_window_s / std::max(o.band_record_interval_s, fastest_s)) + 1;
}

}  // namespace

TensionEstimator::TensionEstimator(TensionOptions options)
    : options_(std::move(options)), max_band_entries_(derived_band_entries(options_)),
      cylinders_(options_.cylinders.size()) {}

PushResult TensionEstimator::push_pressure(std::size_t k, double t0, double dt,
                                           std::span<const double> p) {
  if (k >= cylinders_.size()) {
    PushResult r;
    r.refused = p.size();
    r.reason = "no cylinder " + std::to_string(k + 1) + " in the configuration";
    return r;
  }
  Cylinder& c = cylinders_[k];
  PushResult r = push_block(t0, dt, p, c.last_t_s, [&](double t, double v) {
    const double tension = tension_from_pressure_n(options_.cylinders[k], v);
    // First-order low-pass on an irregular grid: alpha = 1 - exp(-dt / tau).
    if (!c.last_t_s || options_.smoothing_time_constant_s == 0) {
      c.smoothed_tension_n = tension;
    } else {
      const double alpha = 1 - std::exp(-(t - *c.last_t_s) / options_.smoothing_time_constant_s);
      c.smoothed_tension_n += alpha * (tension - c.smoothed_tension_n);
    }
    c.pressure_mpa = v;
    c.last_t_s = t;
    record_band(t);
  }, &options_.rate);
  return r;
}

std::optional<std::string> TensionEstimator::stale_reason(double newest) const {
  for (std::size_t k = 0; k < cylinders_.size(); ++k) {
    if (!cylinders_[k].last_t_s) return "no pressure yet from cylinder " + std::to_string(k + 1);
    if (newest - *cylinders_[k].last_t_s > options_.max_sample_age_s)
      return "pressure of cylinder " + std::to_string(k + 1) + " is stale";
  }
  return std::nullopt;
}

void TensionEstimator::record_band(double t) {
  if (!band_.empty() && t - band_.back().t_s < options_.band_record_interval_s) return;
  if (stale_reason(t)) return;
  double sum = 0;
  for (const auto& c : cylinders_) sum += c.smoothed_tension_n;
  const double mean = sum / double(cylinders_.size());
  if (!(mean > 0)) return;
  BandEntry entry{t, {}};
  for (const auto& c : cylinders_) entry.imbalance.push_back(c.smoothed_tension_n / mean);
  band_.push_back(std::move(entry));
  while (band_.front().t_s < t - options_.band_window_s) band_.pop_front();
  while (band_.size() > max_band_entries_) band_.pop_front();
}

TensionEstimate TensionEstimator::estimate() const {
  TensionEstimate e;
  double newest = -std::numeric_limits<double>::infinity();
  for (const auto& c : cylinders_)
    if (c.last_t_s) newest = std::max(newest, *c.last_t_s);
  if (auto why = stale_reason(newest)) {
    e.reason = *why;
    return e;
  }
  e.t_s = newest;
  for (const auto& c : cylinders_) e.tension_n.push_back(c.smoothed_tension_n);
  for (double t : e.tension_n) e.total_tension_n += t;
  e.mean_tension_n = e.total_tension_n / double(e.tension_n.size());
  if (!(e.mean_tension_n > 0)) {
    e.reason = "mean tension is not positive (check areas and offsets)";
    return e;
  }
  for (double t : e.tension_n) e.imbalance.push_back(t / e.mean_tension_n);
  e.imbalance_min = e.imbalance, e.imbalance_max = e.imbalance;
  for (const auto& entry : band_) {
    for (std::size_t k = 0; k < entry.imbalance.size(); ++k) {
      e.imbalance_min[k] = std::min(e.imbalance_min[k], entry.imbalance[k]);
      e.imbalance_max[k] = std::max(e.imbalance_max[k], entry.imbalance[k]);
    }
  }
  if (!band_.empty()) e.band_covered_s = newest - band_.front().t_s;
  e.valid = true;
  return e;
}

std::optional<std::vector<double>> TensionEstimator::latest_pressures_mpa() const {
  std::vector<double> p;
  for (const auto& c : cylinders_) {
    if (!c.last_t_s) return std::nullopt;
    p.push_back(c.pressure_mpa);
  }
  return p;
}

std::optional<std::vector<double>> TensionEstimator::latest_times_s() const {
  std::vector<double> t;
  for (const auto& c : cylinders_) {
    if (!c.last_t_s) return std::nullopt;
    t.push_back(*c.last_t_s);
  }
  return t;
}

}  // namespace catenary::estimate
