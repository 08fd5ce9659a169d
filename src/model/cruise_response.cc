#include "catenary/model/cruise_response.h"

#include <Eigen/StdVector>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "peak_search.h"

namespace catenary::model {

using cd = std::complex<double>;

namespace {

// Below this |a - b| t a forcing exponential counts as resonant with a mode over the cruise:
// its term is evaluated as t e^{bt} phi1((a - b) t) (Taylor series to x^4, error < 1e-17)
// instead of as two exponentials whose difference would lose log10(1 / |a - b| t) digits.
constexpr double kResonantProduct = 1e-3;

// phi1(x) = (e^x - 1)/x for |x| <= kResonantProduct.
cd phi1_small(cd x) { return 1.0 + x * (0.5 + x * (1.0 / 6 + x * (1.0 / 24 + x / 120.0))); }

// u / v and |v| without library calls (the hot loops divide and compare many complex
// numbers; std::complex division and abs go through __divdc3 and hypot).
inline cd divide(cd u, cd v) {
  const double inv = 1.0 / std::norm(v);
  return cd((u.real() * v.real() + u.imag() * v.imag()) * inv, (u.imag() * v.real() - u.real() * v.imag()) * inv);
}
inline double magnitude(cd v) { return std::sqrt(std::norm(v)); }

// y[i] = Re sum_j c_j e^{s_j (t0 + i dt)} for i < count, and the largest |y| of each block of
// kSampleBlock samples into block_max (when not null). Blocks of 8 samples: y[8b + m] =
// Re sum_j z_j rho_j^m, z_j = c_j e^{s_j (t0 + 8 b dt)}, eight samples of a term in two
// vector registers; z_j is recomputed exactly every kResync blocks so that rounding cannot
// accumulate: each block's product z_j e^{s_j 8 dt} adds at most ~4.4e-16 of |z_j|, so 1024
// of them stay below 5e-13 of it. The exact e^{s t} (a complex exp, sincos inside) costs as
// much as ~10 block updates of the term.
constexpr int kSampleBlock = 8;
void sample_exponentials(const std::vector<cd>& c, const std::vector<cd>& s, double t0, double dt, long count,
                         double* y, double* block_max) {
  constexpr long kResync = 1024;
  constexpr int kBlock = kSampleBlock;
  using Block = Eigen::Array<double, kBlock, 1>;
  const size_t terms = c.size();
  // z_j and e^{s_j 8 dt} as real and imaginary arrays, so that the per-block update of every
  // term is one vectorised loop.
  thread_local std::vector<double> zr, zi, sr, si;
  zr.resize(terms), zi.resize(terms), sr.resize(terms), si.resize(terms);
  std::vector<Block, Eigen::aligned_allocator<Block>> rr(terms), ri(terms);
  for (size_t j = 0; j < terms; ++j) {
    const cd one = std::exp(s[j] * dt);  // e^{s m dt} by powers: rounding 1e-16 per step
    cd r = 1.0;
    for (int m = 0; m < kBlock; ++m) {
      rr[j](m) = r.real();
      ri[j](m) = r.imag();
      r *= one;
    }
    const cd step = std::exp(s[j] * (kBlock * dt));
    sr[j] = step.real();
    si[j] = step.imag();
  }
  const long blocks = (count + kBlock - 1) / kBlock;
  double* __restrict__ pzr = zr.data();
  double* __restrict__ pzi = zi.data();
  const double* __restrict__ psr = sr.data();
  const double* __restrict__ psi = si.data();
  for (long b = 0; b < blocks; ++b) {
    if (b % kResync == 0)
      for (size_t j = 0; j < terms; ++j) {
        const cd z = c[j] * std::exp(s[j] * (t0 + double(b * kBlock) * dt));
        pzr[j] = z.real(), pzi[j] = z.imag();
      }
    // Two accumulators halve the chain of dependent additions.
    Block out = Block::Zero(), out2 = Block::Zero();
    size_t pair = 0;
    for (; pair + 1 < terms; pair += 2) {
      out += pzr[pair] * rr[pair] - pzi[pair] * ri[pair];
      out2 += pzr[pair + 1] * rr[pair + 1] - pzi[pair + 1] * ri[pair + 1];
    }
    if (pair < terms) out += pzr[pair] * rr[pair] - pzi[pair] * ri[pair];
    out += out2;
    for (size_t j = 0; j < terms; ++j) {
      const double nr = pzr[j] * psr[j] - pzi[j] * psi[j];
      pzi[j] = pzr[j] * psi[j] + pzi[j] * psr[j];
      pzr[j] = nr;
    }
    const long first = b * kBlock;
    if (first + kBlock <= count) {
      Eigen::Map<Block>(y + first) = out;
      if (block_max) block_max[b] = out.abs().maxCoeff();
    } else {
      double bm = 0;
      for (long m = 0; first + m < count; ++m) y[first + m] = out(m), bm = std::max(bm, std::abs(out(m)));
      if (block_max) block_max[b] = bm;
    }
  }
}

}  // namespace

cd exp_divided_difference(cd a, cd b, double t) {
  const cd x = (a - b) * t;
  if (std::norm(x) > 1) return divide(std::exp(a * t) - std::exp(b * t), a - b);
  // t e^{(a+b)t/2} sinh(x/2)/(x/2): no cancellation for small x.
  const cd w = 0.5 * x;
  const cd sinhc = std::norm(w) < 1e-8 ? 1.0 + w * w / 6.0 : divide(std::sinh(w), w);
  return t * std::exp(0.5 * (a + b) * t) * sinhc;
}

CruiseSolution::CruiseSolution(const NormalizedModes& modes, const ModalCoefficients& co,
                               double length, double rho, const CruiseInput& in)
    : modes_(&modes),
      scales_(span_scales(length, rho, in.tension_n, in.speed_m_per_s)),
      duration_s_(in.duration_s),
      theta0_(in.theta0_rad),
      rate_(in.speed_m_per_s / in.wheel_radius_m) {
  const int n = modes.mode_count();
  const double m = scales_.modal_mass_kg, w0 = scales_.omega0_rad_per_s, sm = std::sqrt(m);
  const double c = in.speed_m_per_s, xi = in.output_position;
  lambda_ = w0 * co.mu;
  if (in.alpha0) {
    alpha0_ = *in.alpha0;
  } else {
    const Eigen::VectorXd q0 = in.q0.size() == n ? in.q0 : Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd v0 = in.v0.size() == n ? in.v0 : Eigen::VectorXd::Zero(n);
    alpha0_ = model::modal_state(modes, scales_, q0, v0);
  }
  output_ = (2.0 / (sm * w0)) * co.output;

  // e1 and e2 as Im sum_n e_n e^{i Omega_n t}, one complex amplitude per harmonic order.
  std::map<int, std::pair<cd, cd>> orders;  // n -> (e1_n, e2_n)
  auto add = [&](const GrooveExcitation* g, bool sheave) {
    if (!g) return;
    for (const Harmonic& h : g->harmonics()) {
      const cd e = h.amplitude_m * std::exp(cd(0, h.order * theta0_ + h.phase_rad));
      auto& slot = orders[h.order];
      (sheave ? slot.second : slot.first) += e;
    }
  };
  add(in.drum, false);
  add(in.sheave, true);
  for (const auto& [order, e] : orders) {
    const double om = order * rate_;
    const cd e1 = e.first, e2 = e.second;
    const cd acc1 = -om * om * e1, acc2 = -om * om * e2;      // e'' amplitudes
    const cd moving = 2 * c * cd(0, om) * (e2 - e1);           // 2c(e2' - e1'), c' = 0
    omega_.push_back(om);
    boundary_.push_back(cd(0, -1) * ((1 - xi) * e1 + xi * e2));
    for (int k = 0; k < n; ++k) {
      // l_k (0, F/sqrt(m)) = (G e^{i Om t} - G' e^{-i Om t}) / 2i, G from F_n, G' from conj(F_n).
      const cd g = (rho * length * (co.drum(k) * acc1 + co.sheave(k) * acc2) + rho * co.moving(k) * moving) / sm;
      const cd gc = (rho * length * (co.drum(k) * std::conj(acc1) + co.sheave(k) * std::conj(acc2)) +
                     rho * co.moving(k) * std::conj(moving)) / sm;
      pairs_.push_back({k, cd(0, om), g / cd(0, 2)});
      pairs_.push_back({k, cd(0, -om), -gc / cd(0, 2)});
    }
  }
}

Eigen::VectorXcd CruiseSolution::modal_state(double t) const {
  // One exponential per mode and per forcing exponential; E(a, lambda, t) from them, or by
  // exp_divided_difference where a is within 1/t of lambda (no digits lost either way).
  const Eigen::Index n = alpha0_.size();
  Eigen::VectorXcd alpha(n), el(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    el(k) = std::exp(lambda_(k) * t);
    alpha(k) = el(k) * alpha0_(k);
  }
  // pairs_ holds, per order, (+i Omega, -i Omega) for each mode in turn.
  const size_t per_order = size_t(2 * n);
  std::vector<cd> e_plus(omega_.size());
  for (size_t o = 0; o < omega_.size(); ++o) e_plus[o] = std::exp(cd(0, omega_[o] * t));
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    const cd ea = i % 2 == 0 ? e_plus[i / per_order] : std::conj(e_plus[i / per_order]);
    const cd d = p.a - lambda_(p.mode);
    alpha(p.mode) += p.g * (std::norm(d) * t * t > 1 ? divide(ea - el(p.mode), d) : exp_divided_difference(p.a, lambda_(p.mode), t));
  }
  return alpha;
}

double CruiseSolution::displacement_m(double t) const {
  const Eigen::VectorXcd alpha = modal_state(t);
  double y = (output_.array() * alpha.array()).real().sum();
  for (size_t i = 0; i < omega_.size(); ++i) y += (boundary_[i] * std::exp(cd(0, omega_[i] * t))).real();
  return y;
}

void CruiseSolution::state(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  physical_state(*modes_, scales_, modal_state(t), q, v);
}

CruiseSolution::Terms CruiseSolution::terms(const std::vector<bool>& keep, bool resolve_all) const {
  Terms t;
  const double T = duration_s_;
  std::vector<cd> free(static_cast<size_t>(alpha0_.size()));
  for (Eigen::Index k = 0; k < alpha0_.size(); ++k) free[size_t(k)] = alpha0_(k);
  std::vector<cd> forced(omega_.size(), 0.0);  // coefficient of e^{i Omega_n t}
  const size_t per_order = static_cast<size_t>(2 * alpha0_.size());
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    if (!keep[size_t(p.mode)]) continue;
    const cd lam = lambda_(p.mode), d = p.a - lam;
    const cd o = output_(p.mode);
    if (std::norm(d) * T * T < kResonantProduct * kResonantProduct) {
      t.rc.push_back(o * p.g);
      t.rs.push_back(lam);
      t.rd.push_back(d);
      continue;
    }
    // g (e^{at} - e^{lam t}) / d: the free part joins the mode, the forced part its order.
    const cd gd = divide(p.g, d);
    free[size_t(p.mode)] -= gd;
    const size_t order = i / per_order;
    const cd f = o * gd;
    // Pairs alternate +i Omega, -i Omega; Re(f e^{-i Om t}) = Re(conj(f) e^{i Om t}).
    forced[order] += i % 2 == 0 ? f : std::conj(f);
  }
  for (size_t k = 0; k < free.size(); ++k) {
    if (!keep[k]) continue;
    t.c.push_back(output_(Eigen::Index(k)) * free[k]);
    t.s.push_back(lambda_(Eigen::Index(k)));
  }
  for (size_t i = 0; i < omega_.size(); ++i) {
    t.c.push_back(forced[i] + boundary_[i]);
    t.s.push_back(cd(0, omega_[i]));
  }
  // Resolved (16 samples per period): the secular terms and every exponential whose
  // coefficient is above kResolved of the largest term's; the others' magnitudes, a bound on
  // their part of y at any instant, widen the window of candidate peaks instead. A groove
  // harmonic of a few micrometres at a high order, or a mode barely excited, then no longer
  // sets the sampling rate of a response of centimetres.
  double largest = 0;
  for (const cd& c : t.c) largest = std::max(largest, magnitude(c));
  for (const cd& c : t.rc) largest = std::max(largest, magnitude(c) * T);
  for (size_t j = 0; j < t.c.size(); ++j) {
    const double m = magnitude(t.c[j]);
    if (resolve_all || m > kResolved * largest)
      t.resolved_rad_per_s = std::max(t.resolved_rad_per_s, std::abs(t.s[j].imag()));
    else
      t.unresolved_m += m;
  }
  for (size_t j = 0; j < t.rs.size(); ++j)
    t.resolved_rad_per_s = std::max({t.resolved_rad_per_s, std::abs(t.rs[j].imag()), std::abs((t.rs[j] + t.rd[j]).imag())});
  return t;
}

Peak CruiseSolution::peak_of(const Terms& t) const {
  const double T = duration_s_;
  const double f_hi = t.resolved_rad_per_s / (2 * std::acos(-1.0));
  auto value = [&](double time, double* d1, double* d2) {
    cd y = 0, y1 = 0, y2 = 0;
    for (size_t j = 0; j < t.c.size(); ++j) {
      const cd e = t.c[j] * std::exp(t.s[j] * time);
      y += e;
      y1 += t.s[j] * e;
      y2 += t.s[j] * t.s[j] * e;
    }
    for (size_t j = 0; j < t.rc.size(); ++j) {
      // E = e^{s t} h(t), h = t phi1(d t): E' = s E + e^{(s+d)t}, E'' = s E' + (s+d) e^{(s+d)t}.
      const cd es = std::exp(t.rs[j] * time), ea = std::exp((t.rs[j] + t.rd[j]) * time);
      const cd e = es * time * phi1_small(t.rd[j] * time);
      const cd e1 = t.rs[j] * e + ea, e2 = t.rs[j] * e1 + (t.rs[j] + t.rd[j]) * ea;
      y += t.rc[j] * e;
      y1 += t.rc[j] * e1;
      y2 += t.rc[j] * e2;
    }
    if (d1) *d1 = y1.real();
    if (d2) *d2 = y2.real();
    return y.real();
  };
  if (!(T > 0)) return {std::abs(value(0, nullptr, nullptr)), 0};

  // 16 samples per period of the fastest component (at least 8 samples in all).
  const long count = std::clamp<long>(long(std::ceil(T * f_hi * kSamplesPerPeriod)) + 1, 8, kMaxPeakSamples);
  const double dt = T / double(count - 1);
  thread_local std::vector<double> y, block_max;
  y.resize(static_cast<size_t>(count));
  constexpr int kBlock = kSampleBlock;
  const long blocks = (count + kBlock - 1) / kBlock;
  block_max.resize(size_t(blocks));
  sample_exponentials(t.c, t.s, 0.0, dt, count, y.data(), block_max.data());
  for (size_t j = 0; j < t.rc.size(); ++j) {
    cd e = 1.0;
    const cd r = std::exp(t.rs[j] * dt);
    for (long i = 0; i < count; ++i) {
      if (i % 512 == 0) e = std::exp(t.rs[j] * (double(i) * dt));
      const double time = double(i) * dt;
      y[size_t(i)] += (t.rc[j] * e * time * phi1_small(t.rd[j] * time)).real();
      e *= r;
    }
  }
  if (!t.rc.empty()) {  // the secular terms were added after the blocks
    for (long b = 0; b < blocks; ++b) {
      double bm = 0;
      for (long i = b * kBlock; i < std::min(count, (b + 1) * kBlock); ++i) bm = std::max(bm, std::abs(y[size_t(i)]));
      block_max[size_t(b)] = bm;
    }
  }
  return refine_peak(y, dt, [&](double time, double* d1, double* d2) { return value(time, d1, d2); }, 0.0,
                     true, t.unresolved_m, &block_max, kBlock);
}

std::vector<double> CruiseSolution::mode_bounds() const {
  const int n = static_cast<int>(alpha0_.size());
  // Bound on mode k's whole share of y: |output_k| (|alpha_k(0)| + sum |g| min(T, 2/|a - lambda|)),
  // since |E(a, b, t)| <= min(t, 2/|a - b|) when Re a, Re b <= 0.
  std::vector<double> bound(static_cast<size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) bound[size_t(k)] = magnitude(alpha0_(k));
  for (const Pair& p : pairs_) {
    const double d = magnitude(p.a - lambda_(p.mode));
    bound[size_t(p.mode)] += magnitude(p.g) * std::min(duration_s_, d > 0 ? 2 / d : duration_s_);
  }
  for (int k = 0; k < n; ++k) bound[size_t(k)] *= magnitude(output_(k));
  return bound;
}

double CruiseSolution::bound_m() const {
  // y = Re sum_j c_j e^{s_j t} + Re sum_r c_r e^{s_r t} t phi1(d_r t) (terms()), so
  // |y| <= sum |c_j| + sum |c_r| T |phi1| while no exponent grows (Re s <= 0; never so for
  // zeta >= 0 but for rounding: then there is no bound), with |phi1(x)| <= e^|x| <= 1.0011
  // for the secular terms' |x| <= kResonantProduct. The free parts of the modes and the
  // forced responses are summed per exponential (as terms() does, without its vectors), so a
  // cruise that starts in its steady state is not counted twice.
  const Eigen::Index n = alpha0_.size();
  const double T = duration_s_;
  for (Eigen::Index k = 0; k < n; ++k)
    if (lambda_(k).real() * T > 1e-9) return std::numeric_limits<double>::infinity();
  thread_local std::vector<cd> free, forced;
  free.assign(static_cast<size_t>(n), 0.0);
  forced.assign(omega_.size(), 0.0);
  for (Eigen::Index k = 0; k < n; ++k) free[size_t(k)] = alpha0_(k);
  double sum = 0;
  const size_t per_order = static_cast<size_t>(2 * n);
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    const cd d = p.a - lambda_(p.mode);
    const cd o = output_(p.mode);
    if (std::norm(d) * T * T < kResonantProduct * kResonantProduct) {
      sum += magnitude(o * p.g) * T * 1.0011;
      continue;
    }
    const cd gd = divide(p.g, d);
    free[size_t(p.mode)] -= gd;
    const cd f = o * gd;
    forced[i / per_order] += i % 2 == 0 ? f : std::conj(f);
  }
  for (Eigen::Index k = 0; k < n; ++k) sum += magnitude(output_(k) * free[size_t(k)]);
  for (size_t i = 0; i < omega_.size(); ++i) sum += magnitude(forced[i] + boundary_[i]);
  // The terms' own rounding (relative 1e-12 at most, see terms()) must not make the bound fail.
  return sum * (1 + 1e-9);
}

void CruiseSolution::sample_displacement(double first, double step, size_t count, std::vector<double>* out) const {
  const size_t n = static_cast<size_t>(alpha0_.size());
  const Terms t = terms(std::vector<bool>(n, true), true);
  const size_t start = out->size();
  out->resize(start + count);
  double* y = out->data() + start;
  // The exponentials as peak_of samples them (blocks of 8, exact every 8192 samples).
  sample_exponentials(t.c, t.s, first, step, long(count), y, nullptr);
  constexpr size_t kResync = 256;  // steps between exact recomputations (rounding 1e-16 a step)
  for (size_t j = 0; j < t.rc.size(); ++j) {  // rc e^{rs t} t phi1(rd t)
    const cd r = std::exp(t.rs[j] * step);
    cd z;
    for (size_t i = 0; i < count; ++i) {
      const double time = first + double(i) * step;
      if (i % kResync == 0) z = t.rc[j] * std::exp(t.rs[j] * time);
      y[i] += (z * time * phi1_small(t.rd[j] * time)).real();
      z *= r;
    }
  }
}

Peak CruiseSolution::peak() const {
  const int n = static_cast<int>(alpha0_.size());
  const std::vector<double> bound = mode_bounds();
  // Relative to the largest share of y: a mode's, or the grooves' own motion at x_out (which
  // is all of y at creep speeds, where the modes hardly move).
  double largest = *std::max_element(bound.begin(), bound.end());
  for (const cd& w : boundary_) largest = std::max(largest, magnitude(w));
  // Sampled: the modes above kNegligible of the largest (the others are left out); each
  // exponential finely enough for its own frequency when it is above kResolved of the
  // largest term (terms()).
  std::vector<bool> keep(static_cast<size_t>(n));
  double left_out = 0;
  for (int k = 0; k < n; ++k) {
    const double b = bound[size_t(k)];
    keep[size_t(k)] = b > kNegligible * largest;
    if (!keep[size_t(k)]) left_out += b;
  }
  const Terms first = terms(keep, false);
  Peak p = peak_of(first);
  // Again with every mode and every exponential resolved when what was left out or sampled
  // coarser could matter against the peak found (the terms cancel to a small y).
  if (left_out > 10 * kNegligible * p.value_m || first.unresolved_m > kUnresolvedShare * p.value_m) {
    std::fill(keep.begin(), keep.end(), true);
    p = peak_of(terms(keep, true));
  }
  return p;
}

}  // namespace catenary::model
