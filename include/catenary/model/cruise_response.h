// The response of one catenary over a cruise in closed form (docs/model.md, "Closed-form
// cruise"). At constant speed c and tension P (c' = 0) the Galerkin system
//   M q'' + C q' + K q = F,   F(t) = Im sum_n F_n e^{i Omega_n t},  Omega_n = n c / R
// is linear time-invariant with harmonic forcing (the groove harmonics n theta with
// theta' = c/R constant). In the modes of the gyroscopic system (gyroscopic_modes.h),
// alpha_k' = lambda_k alpha_k + l_k f(t) with lambda_k = omega0 mu_k, so from a state
// alpha_k(0) at the cruise's start
//   alpha_k(t) = e^{lambda_k t} alpha_k(0)
//              + sum_n [ g+_kn E(i Omega_n, lambda_k, t) + g-_kn E(-i Omega_n, lambda_k, t) ]
//   E(a, b, t) = (e^{a t} - e^{b t}) / (a - b)           (-> t e^{b t} as a -> b)
// with g+-_kn the projections of the forcing's two exponentials, and the midspan
// displacement y(t) = phi^T q + e1 (1 - x/L) + e2 x/L follows. E is evaluated in a form
// that stays exact at and near resonance over the finite cruise, where the response grows
// like t e^{i omega t}. Pure computation, SI.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/gyroscopic_modes.h"

namespace catenary::model {

// (e^{a t} - e^{b t}) / (a - b), and t e^{b t} when a = b: written as
// e^{b t} t phi1((a - b) t), phi1(x) = (e^x - 1)/x = e^{x/2} sinh(x/2)/(x/2), which loses no
// digits as a -> b (the plain difference loses log10(1/|a - b| t) of them).
std::complex<double> exp_divided_difference(std::complex<double> a, std::complex<double> b, double t);

// The largest |y| over an interval and where it is.
struct Peak {
  double value_m = 0;
  double time_s = 0;
};

// One cruise: constant c and P for duration_s from the state (q0, v0) (natural ordering,
// size N; empty means rest) with the wheel at angle theta0_rad (theta = s/R) at its start.
struct CruiseInput {
  double duration_s = 0;
  double speed_m_per_s = 0;
  double tension_n = 0;
  double wheel_radius_m = 0;
  double theta0_rad = 0;
  double output_position = 0.5;        // x / L of y
  const GrooveExcitation* drum = nullptr;    // e1 at x = 0 (nullptr: none)
  const GrooveExcitation* sheave = nullptr;  // e2 at x = L
  Eigen::VectorXd q0, v0;
  // Instead of (q0, v0): the modal state alpha(0) in these modes (a chain of segments).
  const Eigen::VectorXcd* alpha0 = nullptr;
};

// The cruise's solution: y and the state at any instant of [0, duration] in closed form, and
// the peak of |y|. The modes must be those of A(eps) at this c and P (eps = 4c/(L omega0)),
// from solve_normalized_modes or a ModeTable, with their coefficients at output_position;
// the eigenvalues are taken from coefficients.mu (so that a chain of segments of slightly
// different tension can share one set of vectors). `modes` must outlive the solution.
class CruiseSolution {
 public:
  CruiseSolution(const NormalizedModes& modes, const ModalCoefficients& coefficients,
                 double length_m, double density_kg_per_m, const CruiseInput& input);

  double displacement_m(double t_s) const;       // y(t) at x_out
  void state(double t_s, Eigen::VectorXd* q, Eigen::VectorXd* v) const;
  Eigen::VectorXcd modal_state(double t_s) const;  // alpha(t)

  // max |y| over [0, duration]: y sampled at 16 points per period of its fastest significant
  // exponential, every near-top local maximum refined by a parabola, the best few by Newton
  // steps on y' = 0 with the exact derivatives. Each mode's whole share of y is bounded
  // (|output_k| (|alpha_k(0)| + sum |g| min(T, 2/|a - lambda_k|))): modes bounded below
  // kNegligible of the largest share (a mode's or a groove harmonic's at x_out) are left
  // out. Of the rest, y's exponentials (a mode's free part, a harmonic's forced part with the
  // grooves' own motion) with a coefficient below kResolved of the largest are summed but
  // not resolved by the sampling: the window of candidate peaks widens by twice their
  // magnitudes, and the Newton steps see them. The search is repeated with every mode and
  // every exponential resolved when the left-out bounds add up to more than 10 kNegligible
  // of the peak found, or the unresolved magnitudes to more than kUnresolvedShare of it.
  Peak peak() const;
  // An upper bound on |y| over [0, duration] without sampling: the sum of the magnitudes of
  // y's exponentials (each mode's free part, each harmonic's forced part with the grooves'
  // own motion, each secular term at its largest), which holds while no mode grows (Re
  // lambda_k <= 0). A segment whose bound is below a peak already found elsewhere cannot
  // hold the trip's maximum.
  double bound_m() const;
  // y at first_s + i step_s for i < count (appended to *out), the exponentials by peak_of's
  // sampler (eight samples of a term at once, recomputed exactly every 8192 samples), the
  // secular terms one step at a time (exactly every 256): what displacement_m gives at those
  // instants, for the cost of a few multiplies a sample.
  void sample_displacement(double first_s, double step_s, size_t count, std::vector<double>* out) const;
  static constexpr double kNegligible = 1e-4;
  static constexpr double kResolved = 3e-3;
  static constexpr double kUnresolvedShare = 1e-2;

  double duration_s() const { return duration_s_; }
  double theta_end_rad() const { return theta0_ + rate_ * duration_s_; }

 private:
  struct Pair {          // one forcing exponential acting on one mode
    int mode = 0;
    std::complex<double> a, g;  // exponent i(+-Omega) and its projection g
  };
  // y(t) = Re sum_j c_j e^{s_j t} + Re sum_r c_r e^{s_r t} t phi1(d_r t): the modes in
  // `keep` and the forcing exponentials, with the (near-)resonant pairs kept apart.
  struct Terms {
    std::vector<std::complex<double>> c, s;        // plain exponentials
    std::vector<std::complex<double>> rc, rs, rd;  // secular terms
    double resolved_rad_per_s = 0;                 // the fastest frequency to resolve
    double unresolved_m = 0;                       // bound on the exponentials sampled coarser
  };
  Terms terms(const std::vector<bool>& keep, bool resolve_all) const;
  std::vector<double> mode_bounds() const;  // each mode's whole share of |y|, as in bound_m
  Peak peak_of(const Terms& t) const;

  const NormalizedModes* modes_;
  SpanScales scales_;
  double duration_s_, theta0_, rate_;
  Eigen::VectorXcd lambda_, alpha0_, output_;   // lambda_k, alpha_k(0), kappa * output_k
  std::vector<Pair> pairs_;
  std::vector<std::complex<double>> boundary_;  // -i w_n: y gains Re(boundary_n e^{i Omega_n t})
  std::vector<double> omega_;                   // Omega_n
};

}  // namespace catenary::model
