#include "catenary/model/galerkin.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace catenary::model {

using std::numbers::pi;

double exact_circular_frequency_rad_per_s(int mode, double tension, double speed, double rho,
                                          double length) {
  const double c2 = tension / rho;  // squared wave speed
  if (c2 <= 0) return 0.0;
  return std::max(0.0, mode * pi * (c2 - speed * speed) / (length * std::sqrt(c2)));
}

GalerkinBasis::GalerkinBasis(int mode_count, double length_m, double density)
    : n_(mode_count), length_m_(length_m), rho_(density), g_(Eigen::MatrixXd::Zero(n_, n_)) {
  assert(n_ >= 1 && length_m_ > 0 && rho_ > 0);
  for (int i = 1; i <= n_; ++i) {
    for (int j = 1; j <= n_; ++j) {
      if ((i + j) % 2 == 1) g_(i - 1, j - 1) = 2.0 * i * j / double(i * i - j * j);
    }
  }
}

Eigen::MatrixXd GalerkinBasis::mass() const {
  return modal_mass_kg() * Eigen::MatrixXd::Identity(n_, n_);
}

Eigen::MatrixXd GalerkinBasis::damping(const SpanState& s, double zeta) const {
  Eigen::MatrixXd c = 2.0 * rho_ * s.speed_m_per_s * g_;
  for (int j = 1; j <= n_; ++j) {
    const double w = exact_circular_frequency_rad_per_s(j, s.tension_n, s.speed_m_per_s, rho_,
                                                        length_m_);
    c(j - 1, j - 1) += 2.0 * zeta * w * modal_mass_kg();
  }
  return c;
}

Eigen::MatrixXd GalerkinBasis::stiffness(const SpanState& s) const {
  Eigen::MatrixXd k = rho_ * s.accel_m_per_s2 * g_;
  const double net = s.tension_n - rho_ * s.speed_m_per_s * s.speed_m_per_s;
  for (int j = 1; j <= n_; ++j) k(j - 1, j - 1) += net * (j * pi) * (j * pi) / (2 * length_m_);
  return k;
}

Eigen::VectorXd GalerkinBasis::force(const SpanState& s, const GrooveMotion& e1,
                                     const GrooveMotion& e2) const {
  Eigen::VectorXd f(n_);
  const double moving =
      2 * s.speed_m_per_s * (e2.velocity_m_per_s - e1.velocity_m_per_s) +
      s.accel_m_per_s2 * (e2.displacement_m - e1.displacement_m);
  for (int i = 1; i <= n_; ++i) {
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;  // (-1)^i
    const double ip = i * pi;
    f(i - 1) = -(rho_ * length_m_ / ip) * (e1.accel_m_per_s2 - sign * e2.accel_m_per_s2) -
               (rho_ / ip) * (1 - sign) * moving;
  }
  return f;
}

Eigen::VectorXd GalerkinBasis::shape_at(double x) const {
  Eigen::VectorXd phi(n_);
  for (int j = 1; j <= n_; ++j) phi(j - 1) = std::sin(j * pi * x / length_m_);
  return phi;
}

double GalerkinBasis::displacement_m(const Eigen::VectorXd& q, double x, double e1,
                                     double e2) const {
  return shape_at(x).dot(q) + e1 + (e2 - e1) * x / length_m_;
}

}  // namespace catenary::model
