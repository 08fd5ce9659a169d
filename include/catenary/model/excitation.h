// Boundary excitation of a catenary: groove deflection as harmonics of the wheel's rotation
// angle (paper Eq. 6, written with theta = s/R so the phase stays right while c changes).
// The per-step functions are inline: a trip evaluates them ~83 000 times.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace catenary::model {

struct Harmonic {
  int order = 1;            // n: multiple of the rotation frequency
  double amplitude_m = 0;   // a_n
  double phase_rad = 0;     // phi_n
};

// e, de/dt and d2e/dt2 of one groove at one instant.
struct GrooveMotion {
  double displacement_m = 0;
  double velocity_m_per_s = 0;
  double accel_m_per_s2 = 0;
};

// The wheel's rotation angle and its rates at one instant, with cos(n theta) and
// sin(n theta) for n = 0..tabulated computed once for every groove on wheels of the same
// radius (drum and head sheaves share R).
struct WheelAngle {
  static constexpr int kMaxTabulatedOrder = 16;
  double theta_rad = 0;
  double rate_rad_per_s = 0;      // theta' = c / R
  double accel_rad_per_s2 = 0;    // theta'' = c' / R
  int tabulated = 0;              // cos_n, sin_n hold orders 0..tabulated
  double cos_n[kMaxTabulatedOrder + 1] = {1};
  double sin_n[kMaxTabulatedOrder + 1] = {0};

  // Updates in place from sin and cos of theta (already known to the caller), up to
  // max_order; only orders 0..tabulated are written, so a trip reusing one WheelAngle pays
  // for the orders its harmonics use and nothing else.
  void set(double theta, double rate, double accel, double sin_t, double cos_t, int max_order) {
    theta_rad = theta;
    rate_rad_per_s = rate;
    accel_rad_per_s2 = accel;
    tabulated = std::clamp(max_order, 1, kMaxTabulatedOrder);
    // e^{i n theta} by repeated multiplication, in plain real arithmetic.
    cos_n[0] = 1;
    sin_n[0] = 0;
    cos_n[1] = cos_t;
    sin_n[1] = sin_t;
    for (int n = 2; n <= tabulated; ++n) {
      cos_n[n] = cos_n[n - 1] * cos_t - sin_n[n - 1] * sin_t;
      sin_n[n] = sin_n[n - 1] * cos_t + cos_n[n - 1] * sin_t;
    }
  }
  static WheelAngle of(double theta_rad, double rate_rad_per_s, double accel_rad_per_s2,
                       double sin_theta, double cos_theta, int max_order) {
    WheelAngle w;
    w.set(theta_rad, rate_rad_per_s, accel_rad_per_s2, sin_theta, cos_theta, max_order);
    return w;
  }
  static WheelAngle of(double theta_rad, double rate_rad_per_s, double accel_rad_per_s2,
                       int max_order = kMaxTabulatedOrder) {
    return of(theta_rad, rate_rad_per_s, accel_rad_per_s2, std::sin(theta_rad),
              std::cos(theta_rad), max_order);
  }
};

// e(t) = sum_n a_n sin(n theta + phi_n), with theta(t) = s(t)/R:
//   de/dt   = sum a_n n theta' cos(.)
//   d2e/dt2 = sum a_n (n theta'' cos(.) - (n theta')^2 sin(.)),  theta' = c/R, theta'' = c'/R
class GrooveExcitation {
 public:
  GrooveExcitation() = default;
  explicit GrooveExcitation(std::vector<Harmonic> harmonics);

  GrooveMotion at(const WheelAngle& angle) const;
  GrooveMotion at(double theta_rad, double theta_rate_rad_per_s,
                  double theta_accel_rad_per_s2) const {
    return at(WheelAngle::of(theta_rad, theta_rate_rad_per_s, theta_accel_rad_per_s2));
  }

  const std::vector<Harmonic>& harmonics() const { return harmonics_; }
  bool empty() const { return harmonics_.empty(); }
  int max_order() const { return max_order_; }

 private:
  std::vector<Harmonic> harmonics_;
  std::vector<double> sin_phase_, cos_phase_;  // of each harmonic's phi_n
  int max_order_ = 0;
};

inline GrooveMotion GrooveExcitation::at(const WheelAngle& w) const {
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
