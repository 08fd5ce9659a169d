#include "catenary/model/newmark.h"

#include <Eigen/SVD>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace catenary::model {

namespace {
// Newmark constants for beta = 1/4, gamma = 1/2 (average acceleration).
constexpr double kBeta = 0.25;
constexpr double kGamma = 0.5;
// Relative accuracy to which each step's linear system is solved.
constexpr double kSolveTolerance = 1e-14;
// Above this contraction bound the dense LU is cheaper than red-black sweeps.
constexpr double kMaxKappa = 0.5;
constexpr int kMaxSweeps = 60;
}  // namespace

NewmarkIntegrator::NewmarkIntegrator(const GalerkinBasis& basis, double dt, double zeta)
    : basis_(basis),
      dt_(dt),
      zeta_(zeta),
      no_((basis.mode_count() + 1) / 2),
      ne_(basis.mode_count() / 2),
      m_(basis.modal_mass_kg()),
      rho_(basis.density_kg_per_m()) {
  assert(dt_ > 0 && zeta_ >= 0);
  const Mat& g = basis.gyroscopic();
  b_.resize(no_, ne_);
  for (int a = 0; a < no_; ++a)
    for (int b = 0; b < ne_; ++b) b_(a, b) = g(2 * a, 2 * b + 1);  // modes 2a+1, 2b+2
  b_norm_ = ne_ > 0 ? Eigen::JacobiSVD<Mat>(b_).singularValues()(0) : 0.0;

  auto fill = [&](Vec& v, int count, int first, auto fn) {
    v.resize(count);
    for (int k = 0; k < count; ++k) v(k) = fn(first + 2 * k);
  };
  const double len = basis.length_m();
  using std::numbers::pi;
  fill(j2_o_, no_, 1, [&](int j) { return (j * pi) * (j * pi) / (2 * len); });
  fill(j2_e_, ne_, 2, [&](int j) { return (j * pi) * (j * pi) / (2 * len); });
  fill(j_o_, no_, 1, [](int j) { return double(j); });
  fill(j_e_, ne_, 2, [](int j) { return double(j); });
  fill(inv_jpi_o_, no_, 1, [](int j) { return 1.0 / (j * pi); });
  fill(inv_jpi_e_, ne_, 2, [](int j) { return 1.0 / (j * pi); });
  for (Vec* v : {&q_o_, &v_o_, &a_o_, &d_o_, &cd_o_, &f_o_, &r_o_, &u_o_, &x_o_})
    v->setZero(no_);
  for (Vec* v : {&q_e_, &v_e_, &a_e_, &d_e_, &cd_e_, &f_e_, &r_e_, &u_e_, &x_e_, &prev_})
    v->setZero(ne_);
  prev_.setZero(no_);
  set_output_position(0.5 * len);
}

void NewmarkIntegrator::set_output_position(double x) {
  const Vec phi = basis_.shape_at(x);
  shape_o_.resize(no_);
  shape_e_.resize(ne_);
  for (int a = 0; a < no_; ++a) shape_o_(a) = phi(2 * a);
  for (int b = 0; b < ne_; ++b) shape_e_(b) = phi(2 * b + 1);
}

double NewmarkIntegrator::modal_displacement_at_output_m() const {
  return shape_o_.dot(q_o_) + shape_e_.dot(q_e_);
}

void NewmarkIntegrator::assemble(const SpanState& s) {
  const double a0 = 1.0 / (kBeta * dt_ * dt_);
  const double a1 = kGamma / (kBeta * dt_);
  const double c = s.speed_m_per_s;
  const double w1 = exact_circular_frequency_rad_per_s(1, s.tension_n, c, rho_,
                                                       basis_.length_m());
  const double damp = 2.0 * zeta_ * w1 * m_;  // c_j = 2 zeta (j w1) M_jj
  cd_o_ = damp * j_o_;
  cd_e_ = damp * j_e_;
  const double net = s.tension_n - rho_ * c * c;
  d_o_ = net * j2_o_ + a1 * cd_o_;
  d_o_.array() += a0 * m_;
  d_e_ = net * j2_e_ + a1 * cd_e_;
  d_e_.array() += a0 * m_;
  s_ = rho_ * s.accel_m_per_s2 + a1 * 2.0 * rho_ * c;
  double d_min = d_o_.minCoeff();
  if (ne_ > 0) d_min = std::min(d_min, d_e_.minCoeff());
  kappa_ = d_min > 0 ? std::abs(s_) * b_norm_ / d_min : std::numeric_limits<double>::infinity();
}

void NewmarkIntegrator::force_split(const SpanState& s, const GrooveMotion& e1,
                                    const GrooveMotion& e2) {
  // Odd i: (-1)^i = -1; even i: +1 (see GalerkinBasis::force).
  const double rl = rho_ * basis_.length_m();
  const double moving = 2 * s.speed_m_per_s * (e2.velocity_m_per_s - e1.velocity_m_per_s) +
                        s.accel_m_per_s2 * (e2.displacement_m - e1.displacement_m);
  f_o_ = (-rl * (e1.accel_m_per_s2 + e2.accel_m_per_s2) - 2.0 * rho_ * moving) * inv_jpi_o_;
  f_e_ = (-rl * (e1.accel_m_per_s2 - e2.accel_m_per_s2)) * inv_jpi_e_;
}

void NewmarkIntegrator::start(const SpanState& s, const GrooveMotion& e1,
                              const GrooveMotion& e2, const Eigen::VectorXd& q0,
                              const Eigen::VectorXd& v0) {
  const int n = basis_.mode_count();
  const Vec q = q0.size() == n ? q0 : Vec::Zero(n);
  const Vec v = v0.size() == n ? v0 : Vec::Zero(n);
  const Vec a = (basis_.force(s, e1, e2) - basis_.damping(s, zeta_) * v -
                 basis_.stiffness(s) * q) / m_;
  for (int k = 0; k < no_; ++k) {
    q_o_(k) = q(2 * k);
    v_o_(k) = v(2 * k);
    a_o_(k) = a(2 * k);
  }
  for (int k = 0; k < ne_; ++k) {
    q_e_(k) = q(2 * k + 1);
    v_e_(k) = v(2 * k + 1);
    a_e_(k) = a(2 * k + 1);
  }
  stats_ = {};
}

void NewmarkIntegrator::step(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2) {
  const double a0 = 1.0 / (kBeta * dt_ * dt_);
  const double a1 = kGamma / (kBeta * dt_);
  const double a2 = 1.0 / (kBeta * dt_);
  const double a3 = 1.0 / (2 * kBeta) - 1.0;
  const double a4 = kGamma / kBeta - 1.0;
  // a5 = dt (gamma/(2 beta) - 1) is zero for average acceleration.

  assemble(s);
  force_split(s, e1, e2);
  u_o_ = a1 * q_o_ + a4 * v_o_;
  u_e_ = a1 * q_e_ + a4 * v_e_;
  const double cg = 2.0 * rho_ * s.speed_m_per_s;  // C = 2 rho c G + diag(c_j)
  r_o_ = f_o_ + m_ * (a0 * q_o_ + a2 * v_o_ + a3 * a_o_) + cd_o_.cwiseProduct(u_o_);
  r_e_ = f_e_ + m_ * (a0 * q_e_ + a2 * v_e_ + a3 * a_e_) + cd_e_.cwiseProduct(u_e_);
  if (ne_ > 0 && cg != 0.0) {
    r_o_.noalias() += cg * (b_ * u_e_);
    r_e_.noalias() -= cg * (b_.transpose() * u_o_);
  }

  // Predictor q + dt q' + dt^2/2 q'' as the starting guess.
  x_e_ = q_e_ + dt_ * v_e_ + (0.5 * dt_ * dt_) * a_e_;
  solve(s);

  // q''+ = a0 (q+ - q) - a2 q' - a3 q'';  q'+ = q' + dt ((1 - gamma) q'' + gamma q''+)
  u_o_ = a0 * (x_o_ - q_o_) - a2 * v_o_ - a3 * a_o_;  // u reused as the new q''
  u_e_ = a0 * (x_e_ - q_e_) - a2 * v_e_ - a3 * a_e_;
  v_o_ += dt_ * ((1 - kGamma) * a_o_ + kGamma * u_o_);
  v_e_ += dt_ * ((1 - kGamma) * a_e_ + kGamma * u_e_);
  a_o_.swap(u_o_);
  a_e_.swap(u_e_);
  q_o_.swap(x_o_);
  q_e_.swap(x_e_);
  ++stats_.steps;
}

void NewmarkIntegrator::solve(const SpanState& s) {
  if (!(kappa_ < kMaxKappa)) {
    dense_solve(s);
    return;
  }
  // x_o = D_o^-1 (r_o - s B x_e);  x_e = D_e^-1 (r_e + s B^T x_o)
  const double k2 = kappa_ * kappa_;
  const double bound = k2 / (1.0 - k2);
  x_o_ = (r_o_ - s_ * (b_ * x_e_)).cwiseQuotient(d_o_);
  if (ne_ == 0 || s_ == 0.0) {
    x_e_ = r_e_.cwiseQuotient(d_e_);
    ++stats_.sweeps;
    return;
  }
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    x_e_ = (r_e_ + s_ * (b_.transpose() * x_o_)).cwiseQuotient(d_e_);
    prev_ = x_o_;
    x_o_ = (r_o_ - s_ * (b_ * x_e_)).cwiseQuotient(d_o_);
    ++stats_.sweeps;
    const double change = (x_o_ - prev_).norm();
    if (bound * change <= kSolveTolerance * x_o_.norm() || change == 0.0) return;
  }
  dense_solve(s);  // not reached for kappa < 0.5; kept as a guarantee
}

void NewmarkIntegrator::dense_solve(const SpanState& s) {
  const int n = no_ + ne_;
  if (!lu_valid_ || s.speed_m_per_s != lu_state_.speed_m_per_s ||
      s.accel_m_per_s2 != lu_state_.accel_m_per_s2 || s.tension_n != lu_state_.tension_n) {
    Mat k = Mat::Zero(n, n);
    k.diagonal().head(no_) = d_o_;
    k.diagonal().tail(ne_) = d_e_;
    k.topRightCorner(no_, ne_) = s_ * b_;
    k.bottomLeftCorner(ne_, no_) = -s_ * b_.transpose();
    lu_.compute(k);
    lu_state_ = s;
    lu_valid_ = true;
    ++stats_.factorisations;
  }
  Vec r(n);
  r << r_o_, r_e_;
  const Vec x = lu_.solve(r);
  x_o_ = x.head(no_);
  x_e_ = x.tail(ne_);
  ++stats_.dense_solves;
}

Eigen::VectorXd NewmarkIntegrator::displacement() const {
  Vec q(no_ + ne_);
  for (int k = 0; k < no_; ++k) q(2 * k) = q_o_(k);
  for (int k = 0; k < ne_; ++k) q(2 * k + 1) = q_e_(k);
  return q;
}

Eigen::VectorXd NewmarkIntegrator::velocity() const {
  Vec v(no_ + ne_);
  for (int k = 0; k < no_; ++k) v(2 * k) = v_o_(k);
  for (int k = 0; k < ne_; ++k) v(2 * k + 1) = v_e_(k);
  return v;
}

Eigen::VectorXd NewmarkIntegrator::acceleration() const {
  Vec a(no_ + ne_);
  for (int k = 0; k < no_; ++k) a(2 * k) = a_o_(k);
  for (int k = 0; k < ne_; ++k) a(2 * k + 1) = a_e_(k);
  return a;
}

}  // namespace catenary::model
