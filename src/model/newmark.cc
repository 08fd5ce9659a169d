#include "catenary/model/newmark.h"

#include <Eigen/LU>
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

// Interface of the per-step arithmetic; SizedKernel fixes the block sizes at compile time
// for the common mode counts (no heap temporaries, unrolled 8x8 products at N = 16).
class NewmarkIntegrator::Kernel {
 public:
  virtual ~Kernel() = default;
  virtual void start(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a) = 0;
  // Advances one step and returns the new output (what output() would return), so the
  // caller needs no second virtual call per step.
  virtual double step(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2,
                      NewmarkStats& stats) = 0;
  virtual void state(Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const = 0;
  virtual void set_output_shape(const Eigen::VectorXd& phi) = 0;
  virtual double output() const = 0;
};

namespace {
// y = A x as a sum of A's columns scaled by x's entries: contiguous column loads that
// vectorise, where a coefficient-wise product would walk A's rows with a stride. For fixed
// sizes the sum runs in two register accumulators (even and odd columns), which halves the
// chain of dependent multiply-adds.
template <typename M, typename X, typename Y>
inline void columns_times(const M& a, const X& x, Y& y) {
  if constexpr (Y::SizeAtCompileTime != Eigen::Dynamic && M::ColsAtCompileTime >= 2) {
    Y acc0 = a.col(0) * x(0);
    Y acc1 = a.col(1) * x(1);
    for (Eigen::Index k = 2; k + 1 < a.cols(); k += 2) {
      acc0 += a.col(k) * x(k);
      acc1 += a.col(k + 1) * x(k + 1);
    }
    if (a.cols() % 2) acc0 += a.col(a.cols() - 1) * x(a.cols() - 1);
    y = acc0 + acc1;
  } else {
    y = a.col(0) * x(0);
    for (Eigen::Index k = 1; k < a.cols(); ++k) y += a.col(k) * x(k);
  }
}
}  // namespace

template <int kOdd, int kEven>
class NewmarkIntegrator::SizedKernel final : public NewmarkIntegrator::Kernel {
  using VecO = Eigen::Matrix<double, kOdd, 1>;
  using VecE = Eigen::Matrix<double, kEven, 1>;
  using MatB = Eigen::Matrix<double, kOdd, kEven>;
  using Dense = Eigen::MatrixXd;

 public:
  SizedKernel(const GalerkinBasis& basis, double dt, double zeta)
      : dt_(dt),
        zeta_(zeta),
        no_((basis.mode_count() + 1) / 2),
        ne_(basis.mode_count() / 2),
        m_(basis.modal_mass_kg()),
        rho_(basis.density_kg_per_m()),
        length_(basis.length_m()) {
    const Dense& g = basis.gyroscopic();
    b_.resize(no_, ne_);
    for (int a = 0; a < no_; ++a)
      for (int b = 0; b < ne_; ++b) b_(a, b) = g(2 * a, 2 * b + 1);  // modes 2a+1, 2b+2
    b_t_ = b_.transpose();
    b_norm_ = ne_ > 0 ? Eigen::JacobiSVD<Dense>(Dense(b_)).singularValues()(0) : 0.0;
    using std::numbers::pi;
    auto fill = [](auto& v, int count, int first, auto fn) {
      v.resize(count);
      for (int k = 0; k < count; ++k) v(k) = fn(first + 2 * k);
    };
    fill(j2_o_, no_, 1, [&](int j) { return (j * pi) * (j * pi) / (2 * length_); });
    fill(j2_e_, ne_, 2, [&](int j) { return (j * pi) * (j * pi) / (2 * length_); });
    fill(j_o_, no_, 1, [](int j) { return double(j); });
    fill(j_e_, ne_, 2, [](int j) { return double(j); });
    fill(inv_jpi_o_, no_, 1, [](int j) { return 1.0 / (j * pi); });
    fill(inv_jpi_e_, ne_, 2, [](int j) { return 1.0 / (j * pi); });
    for (VecO* v : {&q_o_, &v_o_, &a_o_, &d_o_, &inv_d_o_, &cd_o_, &r_o_, &x_o_, &shape_o_}) v->setZero(no_);
    for (VecE* v : {&q_e_, &v_e_, &a_e_, &d_e_, &inv_d_e_, &cd_e_, &r_e_, &x_e_, &shape_e_}) v->setZero(ne_);
  }

  void start(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a) override {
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
  }

  void state(Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const override {
    auto merge = [&](Eigen::VectorXd* out, const VecO& o, const VecE& e) {
      if (!out) return;
      out->resize(no_ + ne_);
      for (int k = 0; k < no_; ++k) (*out)(2 * k) = o(k);
      for (int k = 0; k < ne_; ++k) (*out)(2 * k + 1) = e(k);
    };
    merge(q, q_o_, q_e_);
    merge(v, v_o_, v_e_);
    merge(a, a_o_, a_e_);
  }

  void set_output_shape(const Eigen::VectorXd& phi) override {
    for (int a = 0; a < no_; ++a) shape_o_(a) = phi(2 * a);
    for (int b = 0; b < ne_; ++b) shape_e_(b) = phi(2 * b + 1);
  }

  double output() const override { return shape_o_.dot(q_o_) + shape_e_.dot(q_e_); }

  double step(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2,
              NewmarkStats& stats) override {
    constexpr double a3 = 1.0 / (2 * kBeta) - 1.0;  // = 1
    constexpr double a4 = kGamma / kBeta - 1.0;     // = 1
    // a5 = dt (gamma/(2 beta) - 1) is zero for average acceleration.
    const double a0 = 1.0 / (kBeta * dt_ * dt_);
    const double a1 = kGamma / (kBeta * dt_);
    const double a2 = 1.0 / (kBeta * dt_);
    const double c = s.speed_m_per_s;

    // K_eff = D + s G:  D_j = (P - rho c^2)(j pi)^2/(2L) + a1 c_j + a0 M,  s = rho c' + a1 2 rho c.
    const double net = s.tension_n - rho_ * c * c;
    const double am = a0 * m_;
    if (zeta_ > 0) {
      const double w1 = exact_circular_frequency_rad_per_s(1, s.tension_n, c, rho_, length_);
      const double damp = 2.0 * zeta_ * w1 * m_;  // c_j = 2 zeta (j w1) M_jj
      cd_o_ = damp * j_o_;
      cd_e_ = damp * j_e_;
      d_o_ = (net * j2_o_ + a1 * cd_o_).array() + am;
      d_e_ = (net * j2_e_ + a1 * cd_e_).array() + am;
    } else {
      d_o_ = (net * j2_o_).array() + am;
      d_e_ = (net * j2_e_).array() + am;
    }
    s_ = rho_ * s.accel_m_per_s2 + a1 * 2.0 * rho_ * c;
    // D is monotone in j (stiffness and damping both grow with j), so its extremes are the
    // first and last modes.
    double d_min = std::min(d_o_(0), d_o_(no_ - 1));
    if (ne_ > 0) d_min = std::min({d_min, d_e_(0), d_e_(ne_ - 1)});
    kappa_ = d_min > 0 ? std::abs(s_) * b_norm_ / d_min : std::numeric_limits<double>::infinity();
    // The sweeps multiply by D^-1 several times: one division per mode per step.
    inv_d_o_ = d_o_.cwiseInverse();
    inv_d_e_ = d_e_.cwiseInverse();

    // F (see GalerkinBasis::force): odd i have (-1)^i = -1, even i +1.
    const double rl = rho_ * length_;
    const double moving = 2 * c * (e2.velocity_m_per_s - e1.velocity_m_per_s) +
                          s.accel_m_per_s2 * (e2.displacement_m - e1.displacement_m);
    const double f_odd = -rl * (e1.accel_m_per_s2 + e2.accel_m_per_s2) - 2.0 * rho_ * moving;
    const double f_even = -rl * (e1.accel_m_per_s2 - e2.accel_m_per_s2);

    // r = F + M (a0 q + a2 q' + a3 q'') + C u,  u = a1 q + a4 q',  C = 2 rho c G + diag(c_j).
    // r_o_, r_e_ hold all but the G part; solve() folds cg G u into its products with B.
    cg_ = 2.0 * rho_ * c;
    u_o_ = a1 * q_o_ + a4 * v_o_;
    u_e_ = a1 * q_e_ + a4 * v_e_;
    r_o_ = f_odd * inv_jpi_o_ + m_ * (a0 * q_o_ + a2 * v_o_ + a3 * a_o_);
    r_e_ = f_even * inv_jpi_e_ + m_ * (a0 * q_e_ + a2 * v_e_ + a3 * a_e_);
    if (zeta_ > 0) {
      r_o_ += cd_o_.cwiseProduct(u_o_);
      r_e_ += cd_e_.cwiseProduct(u_e_);
    }

    // Predictor q + dt q' + dt^2/2 q'' starts the sweeps.
    x_e_ = q_e_ + dt_ * v_e_ + (0.5 * dt_ * dt_) * a_e_;
    solve(s, stats);

    // q''+ = a0 (q+ - q) - a2 q' - a3 q'';  q'+ = q' + dt ((1 - gamma) q'' + gamma q''+)
    u_o_ = a0 * (x_o_ - q_o_) - a2 * v_o_ - a3 * a_o_;  // u now holds the new q''
    u_e_ = a0 * (x_e_ - q_e_) - a2 * v_e_ - a3 * a_e_;
    v_o_ += dt_ * ((1 - kGamma) * a_o_ + kGamma * u_o_);
    v_e_ += dt_ * ((1 - kGamma) * a_e_ + kGamma * u_e_);
    a_o_ = u_o_;
    a_e_ = u_e_;
    q_o_ = x_o_;
    q_e_ = x_e_;
    ++stats.steps;
    return output();
  }

 private:
  // x = K_eff^-1 r by red-black sweeps. With r = r' + cg G u (r' in r_o_, r_e_):
  //   x_o = D_o^-1 (r'_o + B (cg u_e - s x_e)),  x_e = D_e^-1 (r'_e + B^T (s x_o - cg u_o)),
  // one product with B or B^T per half-sweep. Each sweep contracts the error by kappa^2;
  // iteration stops on the a-posteriori bound kappa^2/(1 - kappa^2) |x_o - x_o,prev|.
  void solve(const SpanState& s, NewmarkStats& stats) {
    if (!(kappa_ < kMaxKappa)) {
      dense_solve(s, stats);
      return;
    }
    if (ne_ == 0) {
      x_o_ = r_o_.cwiseProduct(inv_d_o_);
      ++stats.sweeps;
      return;
    }
    const double k2 = kappa_ * kappa_;
    const double bound = k2 / (1.0 - k2);
    const double tol2 = kSolveTolerance * kSolveTolerance / (bound * bound);
    tmp_e_ = cg_ * u_e_ - s_ * x_e_;
    columns_times(b_, tmp_e_, prod_o_);
    x_o_ = (r_o_ + prod_o_).cwiseProduct(inv_d_o_);
    for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
      tmp_o_ = s_ * x_o_ - cg_ * u_o_;
      columns_times(b_t_, tmp_o_, prod_e_);
      x_e_ = (r_e_ + prod_e_).cwiseProduct(inv_d_e_);
      tmp_e_ = cg_ * u_e_ - s_ * x_e_;
      columns_times(b_, tmp_e_, prod_o_);
      prev_o_ = (r_o_ + prod_o_).cwiseProduct(inv_d_o_);  // the new x_o
      ++stats.sweeps;
      const double change2 = (prev_o_ - x_o_).squaredNorm();
      x_o_.swap(prev_o_);
      if (change2 <= tol2 * x_o_.squaredNorm()) return;
    }
    dense_solve(s, stats);  // not reached for kappa < 0.5; kept as a guarantee
  }

  void dense_solve(const SpanState& s, NewmarkStats& stats) {
    const int n = no_ + ne_;
    if (!lu_valid_ || s.speed_m_per_s != lu_state_.speed_m_per_s ||
        s.accel_m_per_s2 != lu_state_.accel_m_per_s2 || s.tension_n != lu_state_.tension_n) {
      Dense k = Dense::Zero(n, n);
      k.diagonal().head(no_) = d_o_;
      k.diagonal().tail(ne_) = d_e_;
      k.topRightCorner(no_, ne_) = s_ * b_;
      k.bottomLeftCorner(ne_, no_) = -s_ * b_.transpose();
      lu_.compute(k);
      lu_state_ = s;
      lu_valid_ = true;
      ++stats.factorisations;
    }
    Eigen::VectorXd r(n);
    r << r_o_ + cg_ * (b_ * u_e_), r_e_ - cg_ * (b_t_ * u_o_);
    const Eigen::VectorXd x = lu_.solve(r);
    x_o_ = x.head(no_);
    x_e_ = x.tail(ne_);
    ++stats.dense_solves;
  }

  double dt_, zeta_;
  int no_, ne_;      // numbers of odd and even modes
  double m_, rho_, length_;
  MatB b_;           // G restricted to (odd rows, even columns)
  Eigen::Matrix<double, kEven, kOdd> b_t_;
  double b_norm_;    // ||B||_2
  VecO j2_o_, j_o_, inv_jpi_o_, shape_o_;
  VecE j2_e_, j_e_, inv_jpi_e_, shape_e_;
  VecO q_o_, v_o_, a_o_, d_o_, inv_d_o_, cd_o_, r_o_, u_o_, x_o_, tmp_o_, prev_o_, prod_o_;
  VecE q_e_, v_e_, a_e_, d_e_, inv_d_e_, cd_e_, r_e_, u_e_, x_e_, tmp_e_, prod_e_;
  double s_ = 0, cg_ = 0, kappa_ = 0;
  Eigen::PartialPivLU<Dense> lu_;
  SpanState lu_state_{};
  bool lu_valid_ = false;
};

NewmarkIntegrator::NewmarkIntegrator(const GalerkinBasis& basis, double dt, double zeta)
    : basis_(basis), dt_(dt), damping_ratio_(zeta) {
  assert(dt_ > 0 && zeta >= 0);
  switch (basis.mode_count()) {
    case 16: kernel_ = std::make_unique<SizedKernel<8, 8>>(basis, dt, zeta); break;
    case 8: kernel_ = std::make_unique<SizedKernel<4, 4>>(basis, dt, zeta); break;
    case 32: kernel_ = std::make_unique<SizedKernel<16, 16>>(basis, dt, zeta); break;
    default:
      kernel_ = std::make_unique<SizedKernel<Eigen::Dynamic, Eigen::Dynamic>>(basis, dt, zeta);
  }
  set_output_position(0.5 * basis.length_m());
}

NewmarkIntegrator::~NewmarkIntegrator() = default;

void NewmarkIntegrator::start(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2,
                              const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) {
  const int n = basis_.mode_count();
  const Eigen::VectorXd q = q0.size() == n ? q0 : Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd v = v0.size() == n ? v0 : Eigen::VectorXd::Zero(n);
  // q'' = M^-1 (F - C q' - K q) at the starting instant.
  const Eigen::VectorXd a = (basis_.force(s, e1, e2) - basis_.damping(s, damping_ratio_) * v -
                             basis_.stiffness(s) * q) / basis_.modal_mass_kg();
  kernel_->start(q, v, a);
  output_m_ = kernel_->output();
  stats_ = {};
}

void NewmarkIntegrator::step(const SpanState& s, const GrooveMotion& e1, const GrooveMotion& e2) {
  output_m_ = kernel_->step(s, e1, e2, stats_);
}

void NewmarkIntegrator::set_output_position(double x) {
  kernel_->set_output_shape(basis_.shape_at(x));
  output_m_ = kernel_->output();
}

Eigen::VectorXd NewmarkIntegrator::displacement() const {
  Eigen::VectorXd q;
  kernel_->state(&q, nullptr, nullptr);
  return q;
}

Eigen::VectorXd NewmarkIntegrator::velocity() const {
  Eigen::VectorXd v;
  kernel_->state(nullptr, &v, nullptr);
  return v;
}

Eigen::VectorXd NewmarkIntegrator::acceleration() const {
  Eigen::VectorXd a;
  kernel_->state(nullptr, nullptr, &a);
  return a;
}

}  // namespace catenary::model
