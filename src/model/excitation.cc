#include "catenary/model/excitation.h"

#include <algorithm>
#include <cmath>

namespace catenary::model {

WheelAngle WheelAngle::of(double theta, double rate, double accel, double sin_t, double cos_t,
                          int max_order) {
  WheelAngle w;
  w.theta_rad = theta;
  w.rate_rad_per_s = rate;
  w.accel_rad_per_s2 = accel;
  w.tabulated = std::clamp(max_order, 1, kMaxTabulatedOrder);
  // e^{i n theta} by repeated multiplication, in plain real arithmetic.
  w.cos_n[1] = cos_t;
  w.sin_n[1] = sin_t;
  for (int n = 2; n <= w.tabulated; ++n) {
    w.cos_n[n] = w.cos_n[n - 1] * cos_t - w.sin_n[n - 1] * sin_t;
    w.sin_n[n] = w.sin_n[n - 1] * cos_t + w.cos_n[n - 1] * sin_t;
  }
  return w;
}

WheelAngle WheelAngle::of(double theta, double rate, double accel, int max_order) {
  return of(theta, rate, accel, std::sin(theta), std::cos(theta), max_order);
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
  for (size_t k = 0; k < harmonics_.size(); ++k) {
    const Harmonic& h = harmonics_[k];
    const double n = h.order;
    double sn, cn;  // sin and cos of n theta
    if (h.order <= w.tabulated) {
      sn = w.sin_n[h.order];
      cn = w.cos_n[h.order];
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
