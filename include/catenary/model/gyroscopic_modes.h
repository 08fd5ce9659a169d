// Modes of the Galerkin system at constant speed and tension (c' = 0), docs/model.md
// "Closed-form cruise". With M = m I (m = rho L / 2), K = m omega0^2 J^2 (J = diag(1..N),
// omega0 = (pi/L) sqrt(P/rho - c^2)) and C = 2 rho c G + 2 zeta m diag(w_j), the scaled state
//   z = (a, b),  a_j = sqrt(m) j omega0 q_j,  b_j = sqrt(m) q'_j
// obeys
//   z' = omega0 A(eps) z + (0, F / sqrt(m)),   A = [[0, J], [-J, -eps G - 2 zeta' J]]
//   eps   = 4 c / (L omega0)                 (the gyroscopic number, odd in c)
//   zeta' = zeta / sqrt(1 + (pi eps / 4)^2)   (= zeta sqrt(1 - rho c^2 / P))
// so that the modes depend on eps, zeta and N only: one small eigenproblem per tension.
//
// Undamped, A is real skew-symmetric and couples X = (a_odd, b_even) only with
// Y = (a_even, b_odd): A = [[0, W], [-W^T, 0]] in (X, Y), whose eigenvalues are +-i sigma_k
// with sigma_k the singular values of the N x N block W, so an N x N symmetric eigenproblem
// (W^T W) gives them. Damped, the 2N x 2N real eigenproblem is solved.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace catenary::model {

// The eigen-decomposition of A(eps): mu_k (Im > 0, ascending, k = 1..N), right vectors r_k
// (columns, natural ordering a_1..a_N, b_1..b_N) and left vectors l_k (rows) with
// l_k r_j = delta_kj and l_k conj(r_j) = 0. The conjugate modes complete the basis:
//   z = 2 Re sum_k r_k alpha_k,   alpha_k = l_k z.
// Gauge: the a_k component of r_k is real and positive (continuous in eps).
struct NormalizedModes {
  double gyroscopic = 0;    // eps
  double damping_ratio = 0; // zeta
  Eigen::VectorXcd mu;      // N
  Eigen::MatrixXcd right;   // 2N x N
  Eigen::MatrixXcd left;    // N x 2N
  int mode_count() const { return static_cast<int>(mu.size()); }
};

// Solves the eigenproblem of A(eps). nullopt (and *error) when the system has fewer than N
// oscillating modes (an overdamped or unstable mode), which the closed form does not treat.
std::optional<NormalizedModes> solve_normalized_modes(int mode_count, double gyroscopic,
                                                      double damping_ratio, std::string* error);

// The scales that turn the normalised problem into the physical one at speed c, tension P:
//   omega0 = (pi/L) sqrt(P/rho - c^2),  eps = 4 c / (L omega0),  m = rho L / 2.
// Requires P > rho c^2 (below the critical speed).
struct SpanScales {
  double omega0_rad_per_s = 0;
  double gyroscopic = 0;        // eps
  double modal_mass_kg = 0;     // m
  double length_m = 0, density_kg_per_m = 0;
};
SpanScales span_scales(double length_m, double density_kg_per_m, double tension_n,
                       double speed_m_per_s);

// alpha_k = l_k z with z = (sqrt(m) j omega0 q_j, sqrt(m) q'_j); and back, z = 2 Re R alpha.
Eigen::VectorXcd modal_state(const NormalizedModes& modes, const SpanScales& s,
                             const Eigen::VectorXd& q, const Eigen::VectorXd& v);
void physical_state(const NormalizedModes& modes, const SpanScales& s, const Eigen::VectorXcd& alpha,
                    Eigen::VectorXd* q, Eigen::VectorXd* v);

// The projections of the fixed force and output shapes onto the modes (dimensionless):
//   drum_k    = sum_j l_k[b_j] (-1/(j pi))            (F from e1'' per rho L)
//   sheave_k  = sum_j l_k[b_j] ((-1)^j/(j pi))        (F from e2'' per rho L)
//   moving_k  = sum_j l_k[b_j] (-(1-(-1)^j)/(j pi))   (F from 2c(e2'-e1') + c'(e2-e1) per rho)
//   output_k  = sum_j sin(j pi xi) r_k[a_j] / j       (y = (2/(sqrt(m) omega0)) Re sum output_k alpha_k)
//   a_share_k = sum_j l_k[a_j] r_k[a_j]               (the a-part of mode k, 1/2 undamped)
//   accel_k   = sum_j l_k[b_j] (G J^-1 r_k^a)_j        (the rho c' G stiffness seen by mode k)
struct ModalCoefficients {
  Eigen::VectorXcd mu, drum, sheave, moving, output, a_share, accel;
};
ModalCoefficients modal_coefficients(const NormalizedModes& modes, double output_position);

// The modes of A(eps) for eps in [eps_lo, eps_hi] as Chebyshev interpolants of a few exact
// solutions (the modes are analytic in eps): a prediction, a resonance curve or an envelope
// needs thousands of tensions, and an interpolation costs a fraction of a solve. Neighbouring
// nodes share one smooth gauge (each mode turned to overlap its neighbour positively), so
// the table's gauge may differ from a direct solve's by a phase per mode. The node count
// grows until the interpolant agrees with exact solutions at both ends and in the middle:
// vectors (unit length) to kTableTolerance, each eigenvalue to kEigenvalueTolerance of
// itself (a phase error of 1e-10 rad per radian, nothing over a trip). Construction fails
// (nullopt) when no node count up to kMaxTableNodes does, or a node has no modes (see
// solve_normalized_modes).
class ModeTable {
 public:
  static constexpr double kTableTolerance = 1e-8;
  static constexpr double kEigenvalueTolerance = 1e-10;
  static constexpr int kMaxTableNodes = 64;

  static std::optional<ModeTable> build(int mode_count, double damping_ratio,
                                        double output_position, double eps_lo, double eps_hi,
                                        std::string* error);

  int mode_count() const { return n_; }
  double damping_ratio() const { return zeta_; }
  double output_position() const { return xi_; }
  double eps_lo() const { return lo_; }
  double eps_hi() const { return hi_; }
  int node_count() const { return static_cast<int>(nodes_.size()); }
  bool covers(double eps) const;

  // The modes and their coefficients at eps (within [eps_lo, eps_hi], asserted).
  NormalizedModes modes(double eps) const;
  void coefficients(double eps, ModalCoefficients* out) const;
  // At several eps in one product with the table (out resized to eps.size()).
  void coefficients(const std::vector<double>& eps, std::vector<ModalCoefficients>* out) const;
  // Only mu (cheaper).
  void eigenvalues(double eps, Eigen::VectorXcd* mu) const;

 private:
  ModeTable() = default;
  void weights(double eps, std::vector<double>* w) const;

  int n_ = 0;
  double zeta_ = 0, xi_ = 0.5, lo_ = 0, hi_ = 0;
  std::vector<double> nodes_, bary_;
  // One column per node, the complex numbers as pairs of doubles, so that an evaluation is
  // one matrix-vector product: right (2N x N), left (N x 2N, only when damped: undamped,
  // left = right^H) and the coefficients (N x 7: mu, drum, sheave, moving, output, a_share,
  // accel), each column-major.
  Eigen::MatrixXd right_, left_, coeff_;
};

}  // namespace catenary::model
