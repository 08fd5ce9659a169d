#include "catenary/model/cruise_response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <memory>
#include <numbers>

#include "catenary/model/galerkin.h"
#include "catenary/model/natural_frequencies.h"
#include "catenary/model/newmark.h"

namespace catenary::model {
namespace {

using cd = std::complex<double>;
using std::numbers::pi;
constexpr double kRho = 7.86;
constexpr double kLength = 43.74;

// (e^{at} - e^{bt})/(a - b) in long double, by the series t e^{bt} sum (x^k / (k+1)!) for
// small x = (a - b)t and directly otherwise: a reference 3 digits finer than double.
std::complex<long double> reference_dd(cd a, cd b, double t) {
  using ld = long double;
  const std::complex<ld> al(a.real(), a.imag()), bl(b.real(), b.imag());
  const std::complex<ld> x = (al - bl) * ld(t);
  if (std::abs(x) > 0.5L) return (std::exp(al * ld(t)) - std::exp(bl * ld(t))) / (al - bl);
  std::complex<ld> sum = 0, term = 1;
  for (int k = 0; k < 30; ++k) {
    term /= ld(k + 1);
    sum += term;
    term *= x;
  }
  return ld(t) * std::exp(bl * ld(t)) * sum;
}

// The divided difference keeps full precision as a -> b (a plain difference of exponentials
// would lose up to 16 digits) and is t e^{bt} at a = b. Precision: the phases reach
// 8.6 * 58 = 500 rad, whose rounding in double is 500 * 1.1e-16 = 6e-14 of the result.
TEST(CruiseResponse, ExpDividedDifferenceIsExactAtAndNearResonance) {
  const cd b(-0.01, 8.6);
  const double t = 58.0;
  for (double gap : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-4, 1e-2, 0.3, 3.0}) {
    for (cd dir : {cd(0, 1), cd(0, -1), cd(-1, 0), cd(-0.6, 0.8)}) {
      const cd a = b + gap * dir;
      const auto ref = reference_dd(a, b, t);
      const cd got = exp_divided_difference(a, b, t);
      const cd r(double(ref.real()), double(ref.imag()));
      EXPECT_LT(std::abs(got - r), 2e-13 * std::abs(r)) << "gap " << gap;
    }
  }
  EXPECT_LT(std::abs(exp_divided_difference(b, b, t) - t * std::exp(b * t)), 1e-14 * t);
}

struct Span {
  double tension_n, speed_m_per_s, radius_m;
};

// A cruise integrated by Newmark at dt (the reference): y at midspan every step and the
// final state.
struct NewmarkCruise {
  std::vector<double> y;
  Eigen::VectorXd q, v;
};
NewmarkCruise newmark_cruise(const Span& sp, const GrooveExcitation& drum, const GrooveExcitation& sheave,
                             double theta0, double duration, double dt, double zeta, const Eigen::VectorXd& q0,
                             const Eigen::VectorXd& v0, int n = 16) {
  const GalerkinBasis basis(n, kLength, kRho);
  NewmarkIntegrator nm(basis, dt, zeta);
  const SpanState s{sp.speed_m_per_s, 0.0, sp.tension_n};
  const double rate = sp.speed_m_per_s / sp.radius_m;
  auto motion = [&](const GrooveExcitation& g, double t) { return g.at(theta0 + rate * t, rate, 0.0); };
  nm.start(s, motion(drum, 0), motion(sheave, 0), q0, v0);
  NewmarkCruise r;
  const long steps = std::lround(duration / dt);
  auto out = [&](double t) {
    r.y.push_back(nm.modal_displacement_at_output_m() +
                  0.5 * (motion(drum, t).displacement_m + motion(sheave, t).displacement_m));
  };
  out(0);
  for (long k = 1; k <= steps; ++k) {
    const double t = k * dt;
    nm.step(s, motion(drum, t), motion(sheave, t));
    out(t);
  }
  r.q = nm.displacement();
  r.v = nm.velocity();
  return r;
}

// The closed form with its modes (which must outlive it).
struct Closed {
  std::unique_ptr<NormalizedModes> modes;
  std::unique_ptr<CruiseSolution> solution;
  const CruiseSolution* operator->() const { return solution.get(); }
};
Closed closed_cruise(const Span& sp, const GrooveExcitation& drum, const GrooveExcitation& sheave, double theta0,
                     double duration, double zeta, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, int n = 16) {
  const SpanScales s = span_scales(kLength, kRho, sp.tension_n, sp.speed_m_per_s);
  std::string error;
  Closed c;
  c.modes = std::make_unique<NormalizedModes>(*solve_normalized_modes(n, s.gyroscopic, zeta, &error));
  CruiseInput in;
  in.duration_s = duration;
  in.speed_m_per_s = sp.speed_m_per_s;
  in.tension_n = sp.tension_n;
  in.wheel_radius_m = sp.radius_m;
  in.theta0_rad = theta0;
  in.drum = &drum;
  in.sheave = &sheave;
  in.q0 = q0;
  in.v0 = v0;
  c.solution = std::make_unique<CruiseSolution>(*c.modes, modal_coefficients(*c.modes, 0.5), kLength, kRho, in);
  return c;
}

double max_abs(const std::vector<double>& y) {
  double m = 0;
  for (double v : y) m = std::max(m, std::abs(v));
  return m;
}

// A plucked, moving start, three harmonics on both grooves, with and without damping: the
// closed form follows Newmark (dt = 0.25 ms, whose period error on the modes carrying the
// response is below 1e-6) at every step to 0.1 % of the peak, ends in the same state, and
// its peak is the series' maximum to 0.05 %.
TEST(CruiseResponse, ClosedFormFollowsNewmarkFromAnyState) {
  const Span sp{116.5e3, 9.47, 2.25};
  const GrooveExcitation sheave({{2, 4.53e-3, 0.3}, {1, 1.1e-3, 2.0}, {4, 0.4e-3, -1.0}});
  const GrooveExcitation drum({{2, 0.18e-3, 0.0}, {3, 0.3e-3, 1.2}});
  Eigen::VectorXd q0(16), v0(16);
  for (int j = 0; j < 16; ++j) q0(j) = 0.03 / std::pow(j + 1, 3), v0(j) = -0.2 / std::pow(j + 1, 3);
  for (double zeta : {0.0, 0.02}) {
    const double duration = 20, dt = 2.5e-4, theta0 = 1.7;
    const NewmarkCruise ref = newmark_cruise(sp, drum, sheave, theta0, duration, dt, zeta, q0, v0);
    const Closed sol = closed_cruise(sp, drum, sheave, theta0, duration, zeta, q0, v0);
    const double peak = max_abs(ref.y);
    double worst = 0;
    for (size_t i = 0; i < ref.y.size(); i += 37) worst = std::max(worst, std::abs(sol->displacement_m(double(i) * dt) - ref.y[i]));
    EXPECT_LT(worst, 1e-3 * peak) << "zeta " << zeta;
    Eigen::VectorXd q, v;
    sol->state(duration, &q, &v);
    EXPECT_LT((q - ref.q).norm(), 2e-3 * ref.q.norm()) << "zeta " << zeta;
    EXPECT_NEAR(sol->peak().value_m / peak, 1.0, 5e-4) << "zeta " << zeta;
  }
}

// Exactly at resonance (the sheave's 2nd harmonic on the Galerkin f1) and undamped, the
// response from rest grows like t: the closed form is finite, equals Newmark there, and
// its peak over 2T is about twice that over T (to 5 %: the forced beat of the other modes
// rides on the growth).
TEST(CruiseResponse, ExactResonanceGrowsLinearlyAndMatchesNewmark) {
  const double tension = 112e3, speed = 9.47;
  const double f1 = galerkin_natural_frequencies_hz(16, 1, tension, speed, kRho, kLength)[0];
  const Span sp{tension, speed, 2 * speed / (2 * pi * f1)};  // 2 c / R = omega_1
  const GrooveExcitation sheave({{2, 4.53e-3, 0.0}});
  const GrooveExcitation none;
  const double theta0 = 0.4;
  const Closed t1 = closed_cruise(sp, none, sheave, theta0, 30, 0.0, {}, {});
  const Closed t2 = closed_cruise(sp, none, sheave, theta0, 60, 0.0, {}, {});
  const double p1 = t1->peak().value_m, p2 = t2->peak().value_m;
  ASSERT_TRUE(std::isfinite(p1) && std::isfinite(p2));
  EXPECT_NEAR(p2 / p1, 2.0, 0.1);
  const NewmarkCruise ref = newmark_cruise(sp, none, sheave, theta0, 30, 2.5e-4, 0.0, {}, {});
  EXPECT_NEAR(p1 / max_abs(ref.y), 1.0, 1e-3);
  // Detuned by 1e-12 or 1e-7 of the frequency, the answer moves continuously.
  for (double detune : {1e-12, 1e-7}) {
    const Span near{tension, speed, sp.radius_m * (1 + detune)};
    EXPECT_NEAR(closed_cruise(near, none, sheave, theta0, 30, 0.0, {}, {})->peak().value_m / p1, 1.0, 1e-5);
  }
}

// The peak search finds the maximum of a long beating response between its samples: against
// y evaluated every millisecond in closed form.
TEST(CruiseResponse, PeakIsTheMaximumBetweenSamples) {
  const Span sp{121e3, 9.47, 2.25};
  const GrooveExcitation sheave({{2, 4.53e-3, 0.0}, {6, 0.5e-3, 0.0}});
  const GrooveExcitation drum({{2, 0.18e-3, 0.0}});
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(16);
  q0(0) = 0.02;
  q0(2) = 0.004;
  const Closed sol = closed_cruise(sp, drum, sheave, 0.0, 58, 0.0, q0, {});
  double fine = 0, at = 0;
  for (int i = 0; i <= 58000; ++i) {
    const double y = std::abs(sol->displacement_m(i * 1e-3));
    if (y > fine) fine = y, at = i * 1e-3;
  }
  const Peak p = sol->peak();
  // The 1 ms grid itself is within 1 - cos(2 pi 4.4 Hz 0.5 ms) = 4e-5 of the peak.
  EXPECT_NEAR(p.value_m / fine, 1.0, 5e-5);
  EXPECT_GE(p.value_m, fine * (1 - 1e-12));
  // The peak leaves out modes bounded below 1e-4 of the largest (CruiseSolution::peak).
  EXPECT_NEAR(std::abs(sol->displacement_m(p.time_s)) / p.value_m, 1.0, 1e-4);
  EXPECT_NEAR(p.time_s, at, 2e-3);
}

// A response of centimetres (mode 1 plucked, the 2nd harmonic at 1.3 Hz) with small fast
// parts: mode 9 plucked at 2.5e-3 of mode 1 (about 12 Hz) and a 6th harmonic of 5 um (4 Hz).
// Their exponentials are below kResolved (3e-3) of the largest, so the peak search samples y
// for the slow terms only (16 a period of 1.35 Hz instead of 12 Hz) and widens its window of
// candidates by their magnitudes. The maximum is that of y sampled every 0.25 ms over the
// whole cruise (the grid's own error there: 1 - cos(2 pi 12 Hz 0.125 ms) = 4.5e-5 of the
// fast part, 5e-7 of the slow) to the modes the search leaves out, below 10 kNegligible =
// 1e-3 of the peak in all (else it searches again with them); a missed crest of the fast
// part would cost up to twice its share, 5e-3.
TEST(CruiseResponse, SmallFastTermsDoNotHideThePeak) {
  const Span sp{121e3, 9.47, 2.25};
  const GrooveExcitation sheave({{2, 4.53e-3, 0.0}, {6, 5e-6, 0.7}});
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(16);
  q0(0) = 0.02;
  q0(8) = 5e-5;
  for (double zeta : {0.0, 0.01}) {
    const Closed sol = closed_cruise(sp, GrooveExcitation(), sheave, 0.3, 40, zeta, q0, {});
    std::vector<double> y;
    sol->sample_displacement(0, 2.5e-4, size_t(40 / 2.5e-4) + 1, &y);
    const double fine = max_abs(y);
    const Peak p = sol->peak();
    EXPECT_NEAR(p.value_m / fine, 1.0, 1e-3) << "zeta " << zeta;
    EXPECT_NEAR(std::abs(sol->displacement_m(p.time_s)) / p.value_m, 1.0, 1e-4) << "zeta " << zeta;
  }
}


// Cruises of the paper's span for the sampling and the bound: plucked and forced (three
// harmonics on both grooves), undamped and damped; forced from rest; and from rest exactly
// at resonance (the sheave's 2nd harmonic on the Galerkin f1: the secular terms).
std::vector<Closed> sample_cruises() {
  const Span sp{116.5e3, 9.47, 2.25};
  const GrooveExcitation sheave({{2, 4.53e-3, 0.3}, {1, 1.1e-3, 2.0}, {4, 0.4e-3, -1.0}});
  const GrooveExcitation drum({{2, 0.18e-3, 0.0}, {3, 0.3e-3, 1.2}});
  Eigen::VectorXd q0(16), v0(16);
  for (int j = 0; j < 16; ++j) q0(j) = 0.03 / std::pow(j + 1, 3), v0(j) = -0.2 / std::pow(j + 1, 3);
  const double tension = 112e3, speed = 9.47;
  const double f1 = galerkin_natural_frequencies_hz(16, 1, tension, speed, kRho, kLength)[0];
  const Span resonant{tension, speed, 2 * speed / (2 * pi * f1)};
  std::vector<Closed> cases;
  cases.push_back(closed_cruise(sp, drum, sheave, 1.7, 20, 0.0, q0, v0));
  cases.push_back(closed_cruise(sp, drum, sheave, 1.7, 20, 0.02, q0, v0));
  cases.push_back(closed_cruise(sp, drum, sheave, 0.0, 20, 0.0, {}, {}));
  cases.push_back(closed_cruise(resonant, GrooveExcitation(), GrooveExcitation({{2, 4.53e-3, 0.0}}), 0.4, 30, 0.0, {}, {}));
  return cases;
}

// y sampled by the recurrence (what the dominant frequency's spectrum takes) is y in closed
// form at those instants: rounding of the products between exact restarts (every 1024
// blocks of 8 samples for the exponentials, 5e-13 of each term; every 256 samples for the
// secular ones); 1e-9 of the peak leaves room and still catches a wrong term or a step off
// by one.
// On every case of sample_cruises().
TEST(CruiseResponse, SampledDisplacementIsTheClosedForm) {
  const std::vector<Closed> cases = sample_cruises();
  for (size_t c = 0; c < cases.size(); ++c) {
    const Closed& sol = cases[c];
    const double first = 0.013, step = 0.01;
    const size_t count = size_t(std::floor((sol->duration_s() - first) / step)) + 1;
    std::vector<double> y{-1.0};  // appended to, not replaced
    sol->sample_displacement(first, step, count, &y);
    ASSERT_EQ(y.size(), count + 1) << "case " << c;
    EXPECT_EQ(y[0], -1.0);
    const double peak = sol->peak().value_m;
    double worst = 0;
    for (size_t i = 0; i < count; ++i)
      worst = std::max(worst, std::abs(y[i + 1] - sol->displacement_m(first + double(i) * step)));
    EXPECT_LT(worst, 1e-9 * peak) << "case " << c;
  }
}

// The bound holds: no value of y over the cruise (every millisecond, and the peak found) is
// above it, on every case of sample_cruises(); and it is an amplitude sum, not a loose
// multiple (within 3x of the peak for these cases).
TEST(CruiseResponse, BoundIsAboveEveryValue) {
  const std::vector<Closed> cases = sample_cruises();
  for (size_t c = 0; c < cases.size(); ++c) {
    const Closed& sol = cases[c];
    std::vector<double> y;
    sol->sample_displacement(0, 1e-3, size_t(sol->duration_s() / 1e-3) + 1, &y);
    const double bound = sol->bound_m(), peak = sol->peak().value_m;
    EXPECT_GE(bound, max_abs(y)) << "case " << c;
    EXPECT_GE(bound, peak) << "case " << c;
    EXPECT_LT(bound, 3 * peak) << "case " << c;
  }
}

}  // namespace
}  // namespace catenary::model
