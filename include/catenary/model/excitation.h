// Boundary excitation of a catenary: groove deflection as harmonics of the wheel's rotation
// angle (paper Eq. 6, written with theta = s/R so the phase stays right while c changes).
#pragma once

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
// sin(n theta) for n = 0..max_order computed once for every groove on wheels of the same
// radius (drum and head sheaves share R).
struct WheelAngle {
  static constexpr int kMaxTabulatedOrder = 16;
  double theta_rad = 0;
  double rate_rad_per_s = 0;      // theta' = c / R
  double accel_rad_per_s2 = 0;    // theta'' = c' / R
  int tabulated = 0;              // cos_n, sin_n hold orders 0..tabulated
  double cos_n[kMaxTabulatedOrder + 1] = {1};
  double sin_n[kMaxTabulatedOrder + 1] = {0};
  // From sin and cos of theta (already known to the caller), up to max_order.
  static WheelAngle of(double theta_rad, double rate_rad_per_s, double accel_rad_per_s2,
                       double sin_theta, double cos_theta, int max_order);
  static WheelAngle of(double theta_rad, double rate_rad_per_s, double accel_rad_per_s2,
                       int max_order = kMaxTabulatedOrder);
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

}  // namespace catenary::model
