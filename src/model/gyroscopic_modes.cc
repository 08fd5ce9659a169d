#include "catenary/model/gyroscopic_modes.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <numbers>

namespace catenary::model {

namespace {

using cd = std::complex<double>;
using std::numbers::pi;

// G_ij = (1 - (-1)^(i+j)) i j / (i^2 - j^2), natural ordering (docs/model.md).
double gyroscopic_entry(int i, int j) {
  return (i + j) % 2 == 1 ? 2.0 * i * j / double(i * i - j * j) : 0.0;
}

// zeta' = zeta / sqrt(1 + (pi eps / 4)^2): the modal damping 2 zeta w_j m with the exact
// w_j = j omega0 sqrt(1 - c^2 rho / P), in units of omega0.
double scaled_damping(double zeta, double eps) {
  const double x = pi * eps / 4;
  return zeta / std::sqrt(1 + x * x);
}

// A(eps) of the header, natural ordering (a_1..a_N, b_1..b_N).
Eigen::MatrixXd state_matrix(int n, double eps, double zeta) {
  const double zp = scaled_damping(zeta, eps);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (int j = 1; j <= n; ++j) {
    a(j - 1, n + j - 1) = j;
    a(n + j - 1, j - 1) = -j;
    a(n + j - 1, n + j - 1) = -2 * zp * j;
    for (int i = 1; i <= n; ++i) a(n + j - 1, n + i - 1) -= eps * gyroscopic_entry(j, i);
  }
  return a;
}

// Scales mode k so that its a_k component is real and positive (the gauge of the header).
void fix_gauge(int k, Eigen::MatrixXcd& right, Eigen::MatrixXcd* left) {
  cd own = right(k, k);
  if (std::abs(own) < 1e-300) {  // no own component: the largest one instead
    Eigen::Index at = 0;
    right.col(k).cwiseAbs().maxCoeff(&at);
    own = right(at, k);
  }
  const cd s = std::conj(own) / std::abs(own);
  right.col(k) *= s;
  if (left) left->row(k) /= s;
}

}  // namespace

std::optional<NormalizedModes> solve_normalized_modes(int n, double eps, double zeta,
                                                      std::string* error) {
  assert(n >= 1 && zeta >= 0 && zeta < 1);
  NormalizedModes m;
  m.gyroscopic = eps;
  m.damping_ratio = zeta;
  const Eigen::MatrixXd a = state_matrix(n, eps, zeta);
  if (zeta == 0) {
    // X = (a_odd, b_even), Y = (a_even, b_odd), each in order of j.
    std::vector<int> x(static_cast<size_t>(n)), y(static_cast<size_t>(n));
    for (int j = 1; j <= n; ++j) {
      x[size_t(j - 1)] = (j % 2) ? j - 1 : n + j - 1;
      y[size_t(j - 1)] = (j % 2) ? n + j - 1 : j - 1;
    }
    Eigen::MatrixXd w(n, n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) w(r, c) = a(x[size_t(r)], y[size_t(c)]);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(w.transpose() * w);
    if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > 0)) {
      if (error) *error = "the undamped modes have a zero frequency (critical speed)";
      return std::nullopt;
    }
    m.mu.resize(n);
    m.right = Eigen::MatrixXcd::Zero(2 * n, n);
    const double r2 = std::sqrt(0.5);
    for (int k = 0; k < n; ++k) {
      const double sigma = std::sqrt(es.eigenvalues()(k));
      const Eigen::VectorXd v = es.eigenvectors().col(k);
      const Eigen::VectorXd u = w * v / sigma;
      m.mu(k) = cd(0, sigma);
      for (int i = 0; i < n; ++i) {
        m.right(x[size_t(i)], k) = u(i) * r2;
        m.right(y[size_t(i)], k) = cd(0, v(i) * r2);
      }
      fix_gauge(k, m.right, nullptr);
    }
    m.left = m.right.adjoint();
    return m;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(a);
  if (es.info() != Eigen::Success) {
    if (error) *error = "the eigenproblem of the damped modes did not converge";
    return std::nullopt;
  }
  const Eigen::VectorXcd lambda = es.eigenvalues();
  double scale = 0;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) scale = std::max(scale, std::abs(lambda(i)));
  std::vector<int> up;
  for (int i = 0; i < 2 * n; ++i)
    if (lambda(i).imag() > 1e-12 * scale) up.push_back(i);
  if (static_cast<int>(up.size()) != n) {
    if (error) *error = "the damped system has a mode that does not oscillate (overdamped or critical speed)";
    return std::nullopt;
  }
  std::sort(up.begin(), up.end(), [&](int p, int q) { return lambda(p).imag() < lambda(q).imag(); });
  m.mu.resize(n);
  m.right.resize(2 * n, n);
  for (int k = 0; k < n; ++k) {
    m.mu(k) = lambda(up[size_t(k)]);
    m.right.col(k) = es.eigenvectors().col(up[size_t(k)]);
  }
  Eigen::MatrixXcd full(2 * n, 2 * n);
  full << m.right, m.right.conjugate();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(full);
  m.left = lu.inverse().topRows(n);
  for (int k = 0; k < n; ++k) fix_gauge(k, m.right, &m.left);
  return m;
}

SpanScales span_scales(double length, double rho, double tension, double speed) {
  SpanScales s;
  s.length_m = length;
  s.density_kg_per_m = rho;
  s.modal_mass_kg = 0.5 * rho * length;
  s.omega0_rad_per_s = (pi / length) * std::sqrt(std::max(0.0, tension / rho - speed * speed));
  s.gyroscopic = s.omega0_rad_per_s > 0 ? 4 * speed / (length * s.omega0_rad_per_s) : 0.0;
  return s;
}

Eigen::VectorXcd modal_state(const NormalizedModes& modes, const SpanScales& s, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v) {
  const int n = modes.mode_count();
  const double sm = std::sqrt(s.modal_mass_kg);
  Eigen::VectorXd z(2 * n);
  for (int j = 1; j <= n; ++j) {
    z(j - 1) = sm * j * s.omega0_rad_per_s * q(j - 1);
    z(n + j - 1) = sm * v(j - 1);
  }
  return modes.left * z;
}

void physical_state(const NormalizedModes& modes, const SpanScales& s, const Eigen::VectorXcd& alpha,
                    Eigen::VectorXd* q, Eigen::VectorXd* v) {
  const int n = modes.mode_count();
  const double sm = std::sqrt(s.modal_mass_kg);
  const Eigen::VectorXd z = 2 * (modes.right * alpha).real();
  q->resize(n);
  v->resize(n);
  for (int j = 1; j <= n; ++j) {
    (*q)(j - 1) = z(j - 1) / (sm * j * s.omega0_rad_per_s);
    (*v)(j - 1) = z(n + j - 1) / sm;
  }
}

ModalCoefficients modal_coefficients(const NormalizedModes& modes, double xi) {
  const int n = modes.mode_count();
  // The fixed shapes (per rho L, rho) and the midspan sines over j, and G J^-1.
  Eigen::VectorXd drum(n), sheave(n), moving(n), out(n);
  Eigen::MatrixXd g_over_j(n, n);
  for (int j = 1; j <= n; ++j) {
    const double sign = (j % 2 == 0) ? 1.0 : -1.0;  // (-1)^j
    drum(j - 1) = -1.0 / (j * pi);
    sheave(j - 1) = sign / (j * pi);
    moving(j - 1) = -(1 - sign) / (j * pi);
    out(j - 1) = std::sin(j * pi * xi) / double(j);
    for (int i = 1; i <= n; ++i) g_over_j(j - 1, i - 1) = gyroscopic_entry(j, i) / double(i);
  }
  const auto lb = modes.left.rightCols(n);   // l_k[b_j]
  const auto la = modes.left.leftCols(n);    // l_k[a_j]
  const auto ra = modes.right.topRows(n);    // r_k[a_j]
  ModalCoefficients c;
  c.mu = modes.mu;
  c.drum = lb * drum.cast<cd>();
  c.sheave = lb * sheave.cast<cd>();
  c.moving = lb * moving.cast<cd>();
  c.output = ra.transpose() * out.cast<cd>();
  c.a_share = (la.transpose().array() * ra.array()).colwise().sum().transpose();
  const Eigen::MatrixXcd gr = g_over_j.cast<cd>() * ra;    // (G J^-1 r_k^a) per column k
  c.accel = (lb.transpose().array() * gr.array()).colwise().sum().transpose();
  return c;
}

bool ModeTable::covers(double eps) const {
  const double slack = 1e-12 * std::max(1.0, std::abs(hi_) + std::abs(lo_));
  return eps >= lo_ - slack && eps <= hi_ + slack;
}

void ModeTable::weights(double eps, std::vector<double>* w) const {
  const size_t n = nodes_.size();
  w->assign(n, 0.0);
  if (n == 1) {
    (*w)[0] = 1;
    return;
  }
  // Barycentric formula for Chebyshev points of the first kind; at a node, that node.
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = eps - nodes_[i];
    if (d == 0) {
      w->assign(n, 0.0);
      (*w)[i] = 1;
      return;
    }
    (*w)[i] = bary_[i] / d;
    sum += (*w)[i];
  }
  for (double& x : *w) x /= sum;
}

namespace {

// A column of doubles as the complex matrix it holds (rows x cols, column-major).
Eigen::Map<const Eigen::MatrixXcd> as_complex(const Eigen::VectorXd& v, int rows, int cols) {
  return Eigen::Map<const Eigen::MatrixXcd>(reinterpret_cast<const cd*>(v.data()), rows, cols);
}

Eigen::VectorXd flatten(const Eigen::MatrixXcd& m) {
  return Eigen::Map<const Eigen::VectorXd>(reinterpret_cast<const double*>(m.data()), 2 * m.size());
}

}  // namespace

NormalizedModes ModeTable::modes(double eps) const {
  assert(covers(eps));
  std::vector<double> w;
  weights(eps, &w);
  const Eigen::Map<const Eigen::VectorXd> wv(w.data(), Eigen::Index(w.size()));
  NormalizedModes m;
  m.gyroscopic = eps;
  m.damping_ratio = zeta_;
  const Eigen::VectorXd r = right_ * wv;
  m.right = as_complex(r, 2 * n_, n_);
  const Eigen::VectorXd c = coeff_.topRows(2 * n_) * wv;  // mu is the first column
  m.mu = as_complex(c, n_, 1);
  if (zeta_ == 0) {
    m.left = m.right.adjoint();
  } else {
    const Eigen::VectorXd l = left_ * wv;
    m.left = as_complex(l, n_, 2 * n_);
  }
  return m;
}

void ModeTable::coefficients(double eps, ModalCoefficients* out) const {
  assert(covers(eps));
  std::vector<double> w;
  weights(eps, &w);
  const Eigen::Map<const Eigen::VectorXd> wv(w.data(), Eigen::Index(w.size()));
  thread_local Eigen::VectorXd c;
  c.noalias() = coeff_ * wv;
  const auto all = as_complex(c, n_, 7);
  out->mu = all.col(0);
  out->drum = all.col(1);
  out->sheave = all.col(2);
  out->moving = all.col(3);
  out->output = all.col(4);
  out->a_share = all.col(5);
  out->accel = all.col(6);
}

void ModeTable::coefficients(const std::vector<double>& eps, std::vector<ModalCoefficients>* out) const {
  const Eigen::Index m = Eigen::Index(eps.size());
  thread_local Eigen::MatrixXd w, c;
  w.resize(Eigen::Index(nodes_.size()), m);
  std::vector<double> wi;
  for (Eigen::Index j = 0; j < m; ++j) {
    assert(covers(eps[size_t(j)]));
    weights(eps[size_t(j)], &wi);
    w.col(j) = Eigen::Map<const Eigen::VectorXd>(wi.data(), Eigen::Index(wi.size()));
  }
  c.noalias() = coeff_ * w;
  out->resize(eps.size());
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Map<const Eigen::MatrixXcd> all(reinterpret_cast<const cd*>(c.col(j).data()), n_, 7);
    ModalCoefficients& o = (*out)[size_t(j)];
    o.mu = all.col(0);
    o.drum = all.col(1);
    o.sheave = all.col(2);
    o.moving = all.col(3);
    o.output = all.col(4);
    o.a_share = all.col(5);
    o.accel = all.col(6);
  }
}

void ModeTable::eigenvalues(double eps, Eigen::VectorXcd* mu) const {
  assert(covers(eps));
  std::vector<double> w;
  weights(eps, &w);
  const Eigen::Map<const Eigen::VectorXd> wv(w.data(), Eigen::Index(w.size()));
  const Eigen::VectorXd c = coeff_.topRows(2 * n_) * wv;
  *mu = as_complex(c, n_, 1);
}

namespace {

// Turns each mode of `m` by the phase that makes it overlap `ref` positively (real l r' > 0),
// so that neighbouring nodes of a table carry one smooth gauge even where a mode's own
// component passes through zero. Returns the smallest overlap |r_ref^H r| / (|r_ref||r|).
double align_gauge(const NormalizedModes& ref, NormalizedModes& m) {
  double worst = 1;
  for (int k = 0; k < m.mode_count(); ++k) {
    const cd overlap = ref.right.col(k).dot(m.right.col(k));  // r_ref^H r
    const double size = ref.right.col(k).norm() * m.right.col(k).norm();
    worst = std::min(worst, std::abs(overlap) / size);
    if (std::abs(overlap) == 0) continue;
    const cd s = std::conj(overlap) / std::abs(overlap);
    m.right.col(k) *= s;
    m.left.row(k) /= s;
  }
  return worst;
}

}  // namespace

std::optional<ModeTable> ModeTable::build(int n, double zeta, double xi, double lo, double hi,
                                          std::string* error) {
  if (lo > hi) std::swap(lo, hi);
  auto pack = [&](const NormalizedModes& m) {
    const ModalCoefficients c = modal_coefficients(m, xi);
    Eigen::MatrixXcd p(n, 7);
    p << c.mu, c.drum, c.sheave, c.moving, c.output, c.a_share, c.accel;
    return p;
  };
  const double width = hi - lo;
  // 8, 12, 16, 24, ... nodes: the interpolation error falls by about 100 per 4 nodes.
  // A range of 0.05 in eps or more needs 16 nodes at N = 16 (about 100 x less error per 4 nodes).
  int count = width > 1e-12 * std::max(1.0, std::abs(hi)) ? (width >= 0.05 ? 16 : 8) : 1;
  auto next_count = [](int c) { return c < 8 ? 8 : (c % 3 == 0 ? c / 3 * 4 : c / 2 * 3); };
  std::string why;
  auto solve = [&](double eps) {
    auto m = solve_normalized_modes(n, eps, zeta, &why);
    if (!m && error) *error = "modes at eps = " + std::to_string(eps) + ": " + why;
    return m;
  };
  for (; count <= kMaxTableNodes; count = next_count(count)) {
    ModeTable t;
    t.n_ = n;
    t.zeta_ = zeta;
    t.xi_ = xi;
    t.lo_ = lo;
    t.hi_ = hi;
    // Nodes from lo to hi (cos decreasing in i, so i runs backwards), each gauge aligned
    // with its neighbour's.
    std::optional<NormalizedModes> previous;
    double overlap = 1;
    for (int i = count - 1; i >= 0; --i) {
      const double angle = pi * (2 * i + 1) / (2.0 * count);
      const double eps = count == 1 ? 0.5 * (lo + hi) : 0.5 * (lo + hi) + 0.5 * width * std::cos(angle);
      auto m = solve(eps);
      if (!m) return std::nullopt;
      if (previous) overlap = std::min(overlap, align_gauge(*previous, *m));
      const int col = int(t.nodes_.size());
      t.nodes_.push_back(eps);
      t.bary_.push_back((i % 2 ? -1.0 : 1.0) * std::sin(angle));
      if (col == 0) {
        t.right_.resize(4 * n * n, count);
        if (zeta != 0) t.left_.resize(4 * n * n, count);
        t.coeff_.resize(14 * n, count);
      }
      t.right_.col(col) = flatten(m->right);
      if (zeta != 0) t.left_.col(col) = flatten(m->left);
      t.coeff_.col(col) = flatten(pack(*m));
      previous = std::move(m);
    }
    if (count == 1) return t;
    // Check between and outside the nodes: at both ends and in the middle, each exact
    // solution turned into the table's gauge first.
    double worst = overlap < 0.5 ? 1.0 : 0.0;  // neighbours too far apart to follow a mode
    for (double eps : {lo, 0.5 * (lo + hi), hi}) {
      if (worst > kTableTolerance) break;
      auto exact = solve(eps);
      if (!exact) return std::nullopt;
      const NormalizedModes m = t.modes(eps);
      align_gauge(m, *exact);
      // Eigenvalues relative to each (a phase error over a long cruise), vectors absolute
      // (they have unit length).
      worst = std::max(worst, kTableTolerance / kEigenvalueTolerance *
                                  (m.mu - exact->mu).cwiseQuotient(exact->mu).cwiseAbs().maxCoeff());
      worst = std::max(worst, (m.right - exact->right).cwiseAbs().maxCoeff());
      worst = std::max(worst, (m.left - exact->left).cwiseAbs().maxCoeff() /
                                  std::max(1.0, exact->left.cwiseAbs().maxCoeff()));
    }
    if (worst <= kTableTolerance) return t;
    why = "the interpolated modes differ from exact ones by " + std::to_string(worst);
  }
  if (error) *error = "no mode table for eps in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]: " + why;
  return std::nullopt;
}

}  // namespace catenary::model
