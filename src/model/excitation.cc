#include "catenary/model/excitation.h"

#include <algorithm>
#include <cmath>

namespace catenary::model {

namespace {
// Orders up to this are reached by powers of e^{i theta}; higher ones call sin/cos directly.
constexpr int kMaxRecurrenceOrder = 16;
}  // namespace

WheelAngle WheelAngle::of(double theta, double rate, double accel) {
  return {theta, rate, accel, std::sin(theta), std::cos(theta)};
}

GrooveExcitation::GrooveExcitation(std::vector<Harmonic> harmonics)
    : harmonics_(std::move(harmonics)) {
  for (const Harmonic& h : harmonics_) {
    max_order_ = std::max(max_order_, h.order);
    sin_phase_.push_back(std::sin(h.phase_rad));
    cos_phase_.push_back(std::cos(h.phase_rad));
  }
}

GrooveMotion GrooveExcitation::at(const WheelAngle& w) const {
  GrooveMotion m;
  if (harmonics_.empty()) return m;
  // e^{i n theta} for n = 0..max: (cos n theta, sin n theta) by repeated multiplication.
  // Plain real arithmetic: std::complex multiplication adds NaN/Inf recovery we do not need.
  double cos_n[kMaxRecurrenceOrder + 1], sin_n[kMaxRecurrenceOrder + 1];
  const int top = std::min(max_order_, kMaxRecurrenceOrder);
  cos_n[0] = 1.0;
  sin_n[0] = 0.0;
  for (int n = 1; n <= top; ++n) {
    cos_n[n] = cos_n[n - 1] * w.cos_theta - sin_n[n - 1] * w.sin_theta;
    sin_n[n] = sin_n[n - 1] * w.cos_theta + cos_n[n - 1] * w.sin_theta;
  }
  for (size_t k = 0; k < harmonics_.size(); ++k) {
    const Harmonic& h = harmonics_[k];
    const double n = h.order;
    double sn, cn;  // sin and cos of n theta
    if (h.order <= kMaxRecurrenceOrder) {
      sn = sin_n[h.order];
      cn = cos_n[h.order];
    } else {
      sn = std::sin(n * w.theta_rad);
      cn = std::cos(n * w.theta_rad);
    }
    // sin(n theta + phi) and cos(n theta + phi) by the angle-addition formulas.
    const double s = sn * cos_phase_[k] + cn * sin_phase_[k];
    const double c = cn * cos_phase_[k] - sn * sin_phase_[k];
    const double rate = n * w.rate_rad_per_s;
    m.displacement_m += h.amplitude_m * s;
    m.velocity_m_per_s += h.amplitude_m * rate * c;
    m.accel_m_per_s2 += h.amplitude_m * (n * w.accel_rad_per_s2 * c - rate * rate * s);
  }
  return m;
}

}  // namespace catenary::model
