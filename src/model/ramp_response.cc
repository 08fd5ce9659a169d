#include "catenary/model/ramp_response.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <numbers>

#include "catenary/model/tension.h"
#include "peak_search.h"

namespace catenary::model {

using cd = std::complex<double>;

RampForcing ramp_forcing(const HoistParameters& h, const TripProfile& trip, const SpeedProfile& speed,
                         double payload_kg, const GrooveExcitation& drum, const GrooveExcitation& sheave,
                         double xi, double t0, double t1, double max_step) {
  RampForcing r;
  r.steps = std::max(1, int(std::ceil((t1 - t0) / max_step - 1e-9)));
  r.start_s = t0;
  r.step_s = (t1 - t0) / r.steps;
  const KinematicState k0 = speed.at(t0), k1 = speed.at(t1);
  // The ramp's own c' at every node, its ends included (at() gives the next segment's there).
  r.accel_m_per_s2 = (k1.speed_m_per_s - k0.speed_m_per_s) / (t1 - t0);
  const double inv_r = 1.0 / h.wheel_radius_m;
  const double theta_acc = r.accel_m_per_s2 * inv_r;
  const size_t nodes = size_t(r.steps) + 1;
  for (auto* v : {&r.speed_m_per_s, &r.mean_tension_n, &r.drum_accel, &r.sheave_accel, &r.moving, &r.boundary_m})
    v->resize(nodes);
  for (size_t j = 0; j < nodes; ++j) {
    const double t = j + 1 == nodes ? t1 : t0 + double(j) * r.step_s;
    const KinematicState k = speed.at(t);
    const double c = k.speed_m_per_s, theta = k.position_m * inv_r, rate = c * inv_r;
    r.speed_m_per_s[j] = c;
    r.mean_tension_n[j] =
        mean_rope_tension_n(h, payload_kg, hanging_length_m(h, trip, k.position_m), -r.accel_m_per_s2);
    double xa = 0, xb = 0, xc = 0, w = 0;
    auto add = [&](const GrooveExcitation& g, bool is_sheave) {
      for (const Harmonic& hm : g.harmonics()) {
        const double n = hm.order, om = n * rate;
        const double x = 0.5 * om * r.step_s;
        const double sinc = x == 0 ? 1.0 : std::sin(x) / x;
        const double comp = 1.0 / (sinc * sinc);  // the first-order hold's sinc^2, undone
        const double s = std::sin(n * theta + hm.phase_rad), co = std::cos(n * theta + hm.phase_rad);
        const double e = hm.amplitude_m * s, de = hm.amplitude_m * om * co;
        const double dde = hm.amplitude_m * (n * theta_acc * co - om * om * s);
        const double sign = is_sheave ? 1.0 : -1.0;
        (is_sheave ? xb : xa) += comp * dde;
        xc += comp * sign * (2 * c * de + r.accel_m_per_s2 * e);
        w += (is_sheave ? xi : 1 - xi) * e;
      }
    };
    add(drum, false);
    add(sheave, true);
    r.drum_accel[j] = xa;
    r.sheave_accel[j] = xb;
    r.moving[j] = xc;
    r.boundary_m[j] = w;
  }
  return r;
}

double ramp_step_s(double max_forcing, double f1_hz) {
  double h = kMaxRampStepS;
  if (max_forcing > 0) h = std::min(h, 0.5 / max_forcing);
  if (f1_hz > 0) h = std::min(h, 1.0 / (12 * f1_hz));
  return h;
}

namespace {

// phi1(x) = (e^x - 1)/x and phi2(x) = (e^x - 1 - x)/x^2, by series for small |x|.
void phi12(cd x, cd ex, cd* p1, cd* p2) {
  if (std::norm(x) < 1e-4) {  // |x| < 1e-2
    // Taylor to x^5: error below 1e-16 relative.
    *p1 = 1.0 + x * (0.5 + x * (1.0 / 6 + x * (1.0 / 24 + x * (1.0 / 120 + x / 720.0))));
    *p2 = 0.5 + x * (1.0 / 6 + x * (1.0 / 24 + x * (1.0 / 120 + x * (1.0 / 720 + x / 5040.0))));
    return;
  }
  // Divisions by x written as products with conj(x)/|x|^2 (no library call).
  const cd inv = std::conj(x) / std::norm(x);
  const cd a = ex - 1.0, b = a - x;
  auto mul = [](cd u, cd v) { return cd(u.real() * v.real() - u.imag() * v.imag(), u.real() * v.imag() + u.imag() * v.real()); };
  *p1 = mul(a, inv);
  *p2 = mul(mul(b, inv), inv);
}


// What one ramp's steps need, for the kernel below.
struct RampSteps {
  const RampForcing& r;
  const std::vector<double>& eps;
  const std::vector<double>& omega0;
  const std::vector<double>& p;   // P - rho c^2
  const std::vector<int>& edge;   // sub-interval boundaries (node indices)
  double rho, length, sm, m, h;
};

// The steps of a ramp with the modes' arithmetic on real arrays of compile-time size N
// (Eigen then vectorises every line, the sums included): per sub-interval e = e^{lambda h},
// the hold's weights w0, w1, the force projections per unit X_A, X_B, X_C at its start and
// their change over it, and the output's; per step the forcing, the hold and y.
template <int N>
void run_ramp(const RampSteps& st, const ModeTable& table, Eigen::VectorXcd& alpha, std::vector<double>& y) {
  using A = Eigen::Array<double, N, 1>;
  const int n = table.mode_count();
  const RampForcing& r = st.r;
  const double h = st.h, rho_l = st.rho * st.length;
  A ar = alpha.real().array(), ai = alpha.imag().array();
  A er(n), ei(n), w0r(n), w0i(n), w1r(n), w1i(n), par(n), pai(n), pbr(n), pbi(n), pcr(n), pci(n);
  A dar(n), dai(n), dbr(n), dbi(n), dcr(n), dci(n), o_r(n), o_i(n), dor(n), doi(n), g0r(n), g0i(n);
  A g1r(n), g1i(n), nr(n), ni(n);
  Eigen::VectorXcd lam(n), last_x(n), last_e(n);
  const int subs = int(st.edge.size()) - 1;
  // The coefficients at every sub-interval boundary in one product with the table.
  std::vector<double> at(st.edge.size());
  for (size_t s = 0; s < st.edge.size(); ++s) at[s] = st.eps[size_t(st.edge[s])];
  thread_local std::vector<ModalCoefficients> coeff;
  table.coefficients(at, &coeff);
  for (int s = 0; s < subs; ++s) {
    const size_t ja = size_t(st.edge[size_t(s)]), jb = size_t(st.edge[size_t(s + 1)]);
    const ModalCoefficients& ca = coeff[size_t(s)];
    const ModalCoefficients& cb = coeff[size_t(s + 1)];
    const double tau = double(jb - ja) * h;
    // lambda_k, trapezoidal average over the sub-interval; p'/2p = ln(p_b/p_a) / (2 tau).
    const double rate = std::log(st.p[jb] / st.p[ja]) / (2 * tau);
    const double accel_a = st.rho * r.accel_m_per_s2 / (st.m * st.omega0[ja]);
    const double accel_b = st.rho * r.accel_m_per_s2 / (st.m * st.omega0[jb]);
    lam = 0.5 * (st.omega0[ja] * ca.mu - accel_a * ca.accel + st.omega0[jb] * cb.mu - accel_b * cb.accel) +
          0.5 * rate * (ca.a_share + cb.a_share);
    for (int k = 0; k < n; ++k) {
      // e^{lambda h}: exactly on the first sub-interval, then from the previous one's by the
      // small change of lambda (Taylor series to d^5: |d| <= 0.05 keeps it below 1e-11).
      const cd x = lam(k) * h;
      cd ex;
      const cd d = x - last_x(k);
      if (s == 0 || std::norm(d) > 0.0025) {  // |d| > 0.05
        ex = std::exp(x);
      } else {
        const cd grow = 1.0 + d * (1.0 + d * (0.5 + d * (1.0 / 6 + d * (1.0 / 24 + d / 120.0))));
        ex = cd(last_e(k).real() * grow.real() - last_e(k).imag() * grow.imag(),
                last_e(k).real() * grow.imag() + last_e(k).imag() * grow.real());
      }
      last_x(k) = x;
      last_e(k) = ex;
      cd p1, p2;
      phi12(x, ex, &p1, &p2);
      er(k) = ex.real(), ei(k) = ex.imag();
      w0r(k) = h * (p1 - p2).real(), w0i(k) = h * (p1 - p2).imag();
      w1r(k) = h * p2.real(), w1i(k) = h * p2.imag();
    }
    par = ca.drum.real().array(), pai = ca.drum.imag().array();
    pbr = ca.sheave.real().array(), pbi = ca.sheave.imag().array();
    pcr = ca.moving.real().array(), pci = ca.moving.imag().array();
    dar = cb.drum.real().array() - par, dai = cb.drum.imag().array() - pai;
    dbr = cb.sheave.real().array() - pbr, dbi = cb.sheave.imag().array() - pbi;
    dcr = cb.moving.real().array() - pcr, dci = cb.moving.imag().array() - pci;
    o_r = ca.output.real().array(), o_i = ca.output.imag().array();
    dor = cb.output.real().array() - o_r, doi = cb.output.imag().array() - o_i;
    // The forcing at node j per sqrt(m): rho L (e1'', e2'') and rho (moving term).
    auto scalars = [&](size_t j, double* xa, double* xb, double* xc) {
      *xa = rho_l * r.drum_accel[j] / st.sm;
      *xb = rho_l * r.sheave_accel[j] / st.sm;
      *xc = st.rho * r.moving[j] / st.sm;
    };
    double xa, xb, xc;
    scalars(ja, &xa, &xb, &xc);
    g0r = par * xa + pbr * xb + pcr * xc;
    g0i = pai * xa + pbi * xb + pci * xc;
    // kappa = 2/(sqrt(m) omega0), linear in time over the sub-interval (omega0 moves by a few
    // 1e-3 over a ramp: the chord is within 1e-7 of it).
    const double kappa_a = 2.0 / (st.sm * st.omega0[ja]), kappa_b = 2.0 / (st.sm * st.omega0[jb]);
    if (s == 0) y[0] = kappa_a * (o_r * ar - o_i * ai).sum() + r.boundary_m[0];
    const double inv = 1.0 / double(jb - ja);
    for (size_t j = ja; j < jb; ++j) {
      const double f = double(j + 1 - ja) * inv;
      scalars(j + 1, &xa, &xb, &xc);
      const double fa = f * xa, fb = f * xb, fc = f * xc;
      g1r = par * xa + pbr * xb + pcr * xc + dar * fa + dbr * fb + dcr * fc;
      g1i = pai * xa + pbi * xb + pci * xc + dai * fa + dbi * fb + dci * fc;
      // alpha = e alpha + w0 g0 + w1 g1, the complex products written out.
      nr = er * ar - ei * ai + w0r * g0r - w0i * g0i + w1r * g1r - w1i * g1i;
      ni = er * ai + ei * ar + w0r * g0i + w0i * g0r + w1r * g1i + w1i * g1r;
      ar = nr;
      ai = ni;
      g0r = g1r;
      g0i = g1i;
      y[j + 1] = (kappa_a + f * (kappa_b - kappa_a)) * ((o_r + f * dor) * ar - (o_i + f * doi) * ai).sum() +
                 r.boundary_m[j + 1];
    }
  }
  for (int k = 0; k < n; ++k) alpha(k) = cd(ar(k), ai(k));
}

}  // namespace

std::optional<RampResult> integrate_ramp(const RampForcing& r, double b, const ModeTable& table, double length,
                                         double rho, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                                         bool want_state) {
  const int n = table.mode_count();
  const size_t nodes = size_t(r.steps) + 1;
  const double m = 0.5 * rho * length, sm = std::sqrt(m), h = r.step_s;
  // Scales at every node.
  std::vector<double> omega0(nodes), eps(nodes), p(nodes);
  // p = P - rho c^2 > 0 at every node (below the critical speed); omega0 = (pi/L) sqrt(p/rho)
  // and eps = 4c/(L omega0), as span_scales, where the sub-intervals meet (set below).
  for (size_t j = 0; j < nodes; ++j) {
    const double c = r.speed_m_per_s[j];
    p[j] = b * r.mean_tension_n[j] - rho * c * c;
    if (!(p[j] > 0)) return std::nullopt;
  }
  const double pi_l = std::numbers::pi / length, four_l = 4 / length;

  // Sub-intervals of whole steps.
  const int subs = std::max(1, int(std::ceil(double(r.steps) * h / kSubIntervalS - 1e-9)));
  std::vector<int> edge(size_t(subs) + 1);
  for (int s = 0; s <= subs; ++s) edge[size_t(s)] = int(std::lround(double(s) * r.steps / subs));
  for (int e : edge) {
    const size_t j = size_t(e);
    omega0[j] = pi_l * std::sqrt(p[j] / rho);
    eps[j] = four_l * r.speed_m_per_s[j] / omega0[j];
    if (!table.covers(eps[j])) return std::nullopt;
  }

  RampResult out;
  Eigen::VectorXcd alpha = Eigen::VectorXcd::Zero(n);
  const bool at_rest = !(q0.size() == n && v0.size() == n) || (q0.squaredNorm() == 0 && v0.squaredNorm() == 0);
  if (!at_rest) {
    const NormalizedModes start = table.modes(eps[0]);
    alpha = modal_state(start, span_scales(length, rho, b * r.mean_tension_n[0], r.speed_m_per_s[0]), q0, v0);
  }

  std::vector<double> y(nodes, 0.0);
  const RampSteps steps{r, eps, omega0, p, edge, rho, length, sm, m, h};
  switch (n) {
    case 16: run_ramp<16>(steps, table, alpha, y); break;
    case 8: run_ramp<8>(steps, table, alpha, y); break;
    case 32: run_ramp<32>(steps, table, alpha, y); break;
    default: run_ramp<Eigen::Dynamic>(steps, table, alpha, y);
  }
  out.peak = refine_peak(y, h, r.start_s);
  if (!want_state) return out;
  const NormalizedModes end = table.modes(eps[nodes - 1]);
  physical_state(end, span_scales(length, rho, b * r.mean_tension_n[nodes - 1], r.speed_m_per_s[nodes - 1]), alpha,
                 &out.q, &out.v);
  return out;
}

}  // namespace catenary::model
