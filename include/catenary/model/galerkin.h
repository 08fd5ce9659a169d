// Galerkin discretisation of the axially moving string with moving ends (paper Eqs. 7-17,
// re-derived in docs/model.md): U(x,t) = sum_j q_j(t) sin(j pi x / L), j = 1..N, and
//   M q'' + C q' + K q = F
//   M_ij = (rho L / 2) delta_ij
//   C_ij = 2 rho c G_ij                      (+ 2 zeta w_j rho L / 2 on the diagonal)
//   K_ij = (P - rho c^2)(j pi)^2/(2L) delta_ij + rho c' G_ij
//   G_ij = (1 - (-1)^(i+j)) i j / (i^2 - j^2), G_ii = 0   (skew-symmetric)
//   F_i  = -(rho L/(i pi)) (e1'' - (-1)^i e2'') - (rho/(i pi)) (1 - (-1)^i) (2c (e2' - e1') + c' (e2 - e1))
#pragma once

#include <Eigen/Core>

#include "catenary/model/excitation.h"

namespace catenary::model {

// The rope's state that the matrices depend on at one instant.
struct SpanState {
  double speed_m_per_s = 0;    // c
  double accel_m_per_s2 = 0;   // c'
  double tension_n = 0;        // P
};

class GalerkinBasis {
 public:
  GalerkinBasis(int mode_count, double length_m, double density_kg_per_m);

  int mode_count() const { return n_; }
  double length_m() const { return length_m_; }
  double density_kg_per_m() const { return rho_; }
  double modal_mass_kg() const { return 0.5 * rho_ * length_m_; }  // M_jj = rho L / 2

  // G, dense N x N, natural ordering (index j-1 for mode j).
  const Eigen::MatrixXd& gyroscopic() const { return g_; }

  // Dense M, C, K at one instant (natural ordering). damping_ratio adds 2 zeta w_j M_jj on
  // C's diagonal with w_j the exact travelling-string circular frequency of mode j.
  Eigen::MatrixXd mass() const;
  Eigen::MatrixXd damping(const SpanState& s, double damping_ratio) const;
  Eigen::MatrixXd stiffness(const SpanState& s) const;

  // F for the given groove motions at x = 0 (drum, e1) and x = L (sheave, e2).
  Eigen::VectorXd force(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2) const;

  // sin(j pi x / L) for j = 1..N.
  Eigen::VectorXd shape_at(double x_m) const;

  // y(x) = sum_j q_j sin(j pi x / L) + e1 + (e2 - e1) x / L.
  double displacement_m(const Eigen::VectorXd& q, double x_m, double e1_m, double e2_m) const;

 private:
  int n_;
  double length_m_;
  double rho_;
  Eigen::MatrixXd g_;
};

// Circular natural frequency w_j of the travelling string, exact for constant c and P:
//   w_j = j pi (P/rho - c^2) / (L sqrt(P/rho)).  Zero (not negative) at or past critical speed.
double exact_circular_frequency_rad_per_s(int mode, double tension_n, double speed_m_per_s,
                                          double density_kg_per_m, double length_m);

}  // namespace catenary::model
