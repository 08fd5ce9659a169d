// Newmark average-acceleration integration (beta = 1/4, gamma = 1/2) of the Galerkin system
// M q'' + C q' + K q = F, with the matrices evaluated at t_{k+1} (docs/model.md):
//   K_eff = K + (gamma/(beta dt)) C + M/(beta dt^2)
//   r     = F + M (q/(beta dt^2) + q'/(beta dt) + (1/(2beta) - 1) q'')
//             + C ((gamma/(beta dt)) q + (gamma/beta - 1) q' + dt (gamma/(2beta) - 1) q'')
//
// The structure is exploited rather than refactorising a dense K_eff each step. M is a
// multiple of I and the speed enters C and K only through the skew matrix G, so
//   K_eff = D + s G,  D diagonal,  s = rho c' + (gamma/(beta dt)) 2 rho c.
// G couples only modes of opposite parity, so in (odd, even) ordering
//   K_eff = [D_o  sB; -sB^T  D_e]
// and red-black (block Gauss-Seidel) sweeps converge by a factor kappa^2 per sweep with
// kappa = |s| ||B||_2 / min D, about 1e-2 at the paper's hoist and dt = 1 ms. Sweeps stop when
// the a-posteriori bound kappa^2/(1-kappa^2) |dx| falls below 1e-14 |x|. Where kappa >= 0.5
// (very large dt, near-critical speed) a dense LU of K_eff is used instead, refactorised only
// when c, c' or P change.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "catenary/model/galerkin.h"

namespace catenary::model {

struct NewmarkStats {
  long steps = 0;
  long sweeps = 0;           // red-black sweeps in all
  long dense_solves = 0;     // steps solved by the dense fallback
  long factorisations = 0;   // dense LU factorisations
};

class NewmarkIntegrator {
 public:
  NewmarkIntegrator(const GalerkinBasis& basis, double time_step_s, double damping_ratio);

  // Sets q and q' (natural ordering, size N; empty means zero) and q'' from the equation of
  // motion at the starting instant: q'' = M^-1 (F - C q' - K q).
  void start(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2,
             const Eigen::VectorXd& q0 = {}, const Eigen::VectorXd& v0 = {});

  // Advances by one time step; s, e1 and e2 are those of the new instant t + dt.
  void step(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2);

  // Modal state in natural ordering (index j-1 for mode j).
  Eigen::VectorXd displacement() const;
  Eigen::VectorXd velocity() const;
  Eigen::VectorXd acceleration() const;

  // sum_j q_j sin(j pi x / L) at the position set by set_output_position (default L/2).
  void set_output_position(double x_m);
  double modal_displacement_at_output_m() const;

  double time_step_s() const { return dt_; }
  const NewmarkStats& stats() const { return stats_; }

 private:
  using Vec = Eigen::VectorXd;
  using Mat = Eigen::MatrixXd;

  // D (split ordering) and s of K_eff = D + s G at one instant; also the modal damping c_j.
  void assemble(const SpanState& s);
  void force_split(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2);
  void solve(const SpanState& s);  // x = K_eff^-1 r, from the predictor in x
  void dense_solve(const SpanState& s);

  const GalerkinBasis& basis_;
  double dt_;
  double zeta_;
  int no_, ne_;           // number of odd and of even modes
  double m_;              // modal mass rho L / 2
  double rho_;
  double b_norm_;         // ||B||_2
  Mat b_;                 // G restricted to (odd rows, even columns)
  Vec j2_o_, j2_e_;       // (j pi)^2 / (2L)
  Vec j_o_, j_e_;         // j
  Vec inv_jpi_o_, inv_jpi_e_;  // 1/(j pi)
  Vec shape_o_, shape_e_; // sin(j pi x / L) at the output position

  // State, split into odd and even modes.
  Vec q_o_, q_e_, v_o_, v_e_, a_o_, a_e_;
  // Work space.
  Vec d_o_, d_e_, cd_o_, cd_e_, f_o_, f_e_, r_o_, r_e_, u_o_, u_e_, x_o_, x_e_, prev_;
  double s_ = 0;
  double kappa_ = 0;

  Eigen::PartialPivLU<Mat> lu_;
  SpanState lu_state_{-1, -1, -1};
  bool lu_valid_ = false;

  NewmarkStats stats_;
};

}  // namespace catenary::model
