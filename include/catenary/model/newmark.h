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
#include <memory>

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
  ~NewmarkIntegrator();
  NewmarkIntegrator(const NewmarkIntegrator&) = delete;
  NewmarkIntegrator& operator=(const NewmarkIntegrator&) = delete;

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
  double modal_displacement_at_output_m() const { return output_m_; }

  double time_step_s() const { return dt_; }
  const NewmarkStats& stats() const { return stats_; }

 private:
  class Kernel;  // the per-step arithmetic, sized at compile time for common N
  template <int kOdd, int kEven>
  class SizedKernel;

  const GalerkinBasis& basis_;
  double dt_;
  double damping_ratio_;
  std::unique_ptr<Kernel> kernel_;
  NewmarkStats stats_;
  double output_m_ = 0;  // modal displacement at the output position, kept by start/step
};

}  // namespace catenary::model
