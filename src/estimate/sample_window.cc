#include "catenary/estimate/sample_window.h"

#include <cmath>

namespace catenary::estimate {

void PushResult::merge(const PushResult& other) {
  if (reason.empty()) reason = other.reason;
  accepted += other.accepted;
  refused += other.refused;
}

std::optional<std::string> check_block(double t0_s, double dt_s, std::size_t count) {
  if (!std::isfinite(t0_s)) return "block start time is not a finite number";
  if (count > 1 && !(std::isfinite(dt_s) && dt_s > 0))
    return "sample spacing dt must be a finite number > 0 s";
  return std::nullopt;
}

std::optional<std::string> check_sample(double t_s, double value, std::optional<double> last_t_s) {
  if (!std::isfinite(value)) return "sample is missing or not a finite number";
  if (last_t_s && !(t_s > *last_t_s)) return "sample time does not increase (duplicate or out of order)";
  return std::nullopt;
}

std::optional<double> SampleWindow::last_t_s() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.back().t_s;
}

PushResult SampleWindow::push(double t0_s, double dt_s, std::span<const double> values) {
  PushResult r = push_block(t0_s, dt_s, values, last_t_s(),
                            [this](double t, double v) { samples_.push_back({t, v}); });
  if (!samples_.empty()) {
    const double oldest = samples_.back().t_s - span_s_;
    while (samples_.front().t_s < oldest) samples_.pop_front();
  }
  return r;
}

}  // namespace catenary::estimate
