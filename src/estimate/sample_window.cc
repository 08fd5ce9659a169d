#include "catenary/estimate/sample_window.h"

#include <cmath>
#include <cstdio>

namespace catenary::estimate {

namespace {

std::string hz(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g Hz", v);
  return text;
}

}  // namespace

void PushResult::merge(const PushResult& other) {
  if (reason.empty()) reason = other.reason;
  accepted += other.accepted;
  refused += other.refused;
}

std::optional<std::string> RateLimits::problem() const {
  if (!(std::isfinite(max_hz) && max_hz > 0)) return "max_hz must be a finite number > 0";
  if (!(min_hz >= 0 && min_hz <= max_hz)) return "min_hz must be in [0, max_hz]";
  return std::nullopt;
}

std::size_t RateLimits::max_samples(double span_s) const {
  return std::size_t(std::floor(span_s * max_hz)) + 1;
}

std::optional<std::string> check_block(double t0_s, double dt_s, std::size_t count,
                                       const RateLimits* limits) {
  if (!std::isfinite(t0_s)) return "block start time is not a finite number";
  if (count > 1 && !(std::isfinite(dt_s) && dt_s > 0))
    return "sample spacing dt must be a finite number > 0 s";
  if (count > 1 && limits) {
    // 1 / dt against the limits, so that the message speaks of the rate the sender used.
    const double rate_hz = 1 / dt_s;
    if (rate_hz > limits->max_hz * (1 + 1e-9))
      return "sample rate 1/dt = " + hz(rate_hz) + " is above this stream's maximum " + hz(limits->max_hz);
    if (rate_hz < limits->min_hz * (1 - 1e-9))
      return "sample rate 1/dt = " + hz(rate_hz) + " is below this stream's minimum " + hz(limits->min_hz);
  }
  return std::nullopt;
}

std::optional<std::string> check_sample(double t_s, double value, std::optional<double> last_t_s,
                                        const RateLimits* limits) {
  if (!std::isfinite(value)) return "sample is missing or not a finite number";
  if (last_t_s && !(t_s > *last_t_s)) return "sample time does not increase (duplicate or out of order)";
  if (last_t_s && limits && t_s - *last_t_s < 0.5 / limits->max_hz)
    return "sample follows the previous one by less than half the shortest interval 1/" + hz(limits->max_hz);
  return std::nullopt;
}

SampleWindow::SampleWindow(double span_s, RateLimits rate, std::size_t max_samples)
    : span_s_(span_s), rate_(rate),
      max_samples_(max_samples > 0 ? max_samples : rate.max_samples(span_s)) {}

std::optional<double> SampleWindow::last_t_s() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.back().t_s;
}

PushResult SampleWindow::push(double t0_s, double dt_s, std::span<const double> values) {
  PushResult r = push_block(
      t0_s, dt_s, values, last_t_s(), [this](double t, double v) { samples_.push_back({t, v}); }, &rate_);
  if (!samples_.empty()) {
    const double oldest = samples_.back().t_s - span_s_;
    while (samples_.front().t_s < oldest) samples_.pop_front();
    while (samples_.size() > max_samples_) samples_.pop_front();
  }
  return r;
}

}  // namespace catenary::estimate
