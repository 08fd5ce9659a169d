#include "catenary/model/newmark.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>

namespace catenary::model {
namespace {

using std::numbers::pi;
constexpr double kTension = 129.5e3;
constexpr double kRho = 7.86;
constexpr double kLength = 43.74;

// Free vibration energy 1/2 q'^T M q' + 1/2 q^T K q (c = 0, so K is symmetric).
double energy_j(const GalerkinBasis& basis, const NewmarkIntegrator& nm, const SpanState& s) {
  const Eigen::VectorXd q = nm.displacement(), v = nm.velocity();
  return 0.5 * basis.modal_mass_kg() * v.squaredNorm() + 0.5 * q.dot(basis.stiffness(s) * q);
}

// model.md check 3: free vibration with c = 0, zeta = 0 keeps its energy. Average
// acceleration conserves it exactly in exact arithmetic; 1e-10 allows round-off over 2e5 steps.
TEST(Newmark, FreeVibrationOfStationaryStringKeepsItsEnergy) {
  const GalerkinBasis basis(16, kLength, kRho);
  NewmarkIntegrator nm(basis, 1e-3, 0.0);
  const SpanState s{0.0, 0.0, kTension};
  Eigen::VectorXd q0(16);
  for (int j = 0; j < 16; ++j) q0(j) = 0.1 / ((j + 1) * (j + 1));  // a plucked shape
  nm.start(s, {}, {}, q0);
  const double e0 = energy_j(basis, nm, s);
  for (int k = 0; k < 200000; ++k) nm.step(s, {}, {});
  EXPECT_NEAR(energy_j(basis, nm, s) / e0, 1.0, 1e-10);
}

// The structured solver against a textbook Newmark with a dense LU of K_eff every step, on an
// accelerating, damped, forced run where every matrix changes each step.
TEST(Newmark, StructuredSolverAgreesWithDenseTextbookNewmark) {
  const int n = 16;
  const double dt = 1e-3, zeta = 0.02;
  const GalerkinBasis basis(n, kLength, kRho);
  NewmarkIntegrator nm(basis, dt, zeta);
  const GrooveExcitation sheave({{2, 4.5e-3, 0.3}, {1, 1e-3, 1.0}});
  auto at = [&](double t) {
    const double c = 0.75 * t, pos = 0.375 * t * t;
    SpanState s{c, 0.75, kTension * (1 - 0.01 * t)};
    return std::pair{s, sheave.at(pos / 2.25, c / 2.25, 0.75 / 2.25)};
  };
  auto [s0, e0] = at(0.0);
  nm.start(s0, {}, e0);

  // Reference: Newmark exactly as written in docs/model.md.
  const double beta = 0.25, gamma = 0.5;
  const Eigen::MatrixXd m = basis.mass();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = q;
  Eigen::VectorXd a = m.inverse() * basis.force(s0, {}, e0);
  for (int k = 1; k <= 10000; ++k) {  // 10 s of acceleration to 7.5 m/s
    auto [s, e2] = at(k * dt);
    const Eigen::MatrixXd c = basis.damping(s, zeta), kk = basis.stiffness(s);
    const Eigen::MatrixXd keff = kk + (gamma / (beta * dt)) * c + m / (beta * dt * dt);
    const Eigen::VectorXd r =
        basis.force(s, {}, e2) +
        m * (q / (beta * dt * dt) + v / (beta * dt) + (1 / (2 * beta) - 1) * a) +
        c * ((gamma / (beta * dt)) * q + (gamma / beta - 1) * v + dt * (gamma / (2 * beta) - 1) * a);
    const Eigen::VectorXd qn = keff.partialPivLu().solve(r);
    const Eigen::VectorXd an = (qn - q) / (beta * dt * dt) - v / (beta * dt) - (1 / (2 * beta) - 1) * a;
    v += dt * ((1 - gamma) * a + gamma * an);
    q = qn;
    a = an;
    nm.step(s, {}, e2);
  }
  EXPECT_LT((nm.displacement() - q).norm(), 1e-9 * q.norm());
  EXPECT_LT((nm.velocity() - v).norm(), 1e-9 * v.norm());
  EXPECT_EQ(nm.stats().dense_solves, 0);
  // kappa ~ 1e-2 here: at most a few sweeps per step.
  EXPECT_LE(nm.stats().sweeps, 5 * nm.stats().steps);
}

// With a huge time step the red-black sweeps would converge slowly: the dense LU takes over
// and still solves K_eff q = r exactly.
TEST(Newmark, DenseFallbackGivesTheSameStepAsSweeps) {
  const GalerkinBasis basis(8, kLength, kRho);
  const SpanState s{60.0, 0.0, kTension};
  const GrooveExcitation sheave({{2, 4e-3, 0.0}});
  for (double dt : {2e-3, 0.5}) {
    NewmarkIntegrator nm(basis, dt, 0.0);
    nm.start(s, {}, sheave.at(0, 60 / 2.25, 0));
    nm.step(s, {}, sheave.at(60 * dt / 2.25, 60 / 2.25, 0));
    // Check the new state against K_eff q = r assembled densely.
    const double beta = 0.25, gamma = 0.5;
    const Eigen::MatrixXd m = basis.mass(), c = basis.damping(s, 0), k = basis.stiffness(s);
    NewmarkIntegrator ref(basis, dt, 0.0);
    ref.start(s, {}, sheave.at(0, 60 / 2.25, 0));
    const Eigen::VectorXd a = ref.acceleration();
    const Eigen::MatrixXd keff = k + (gamma / (beta * dt)) * c + m / (beta * dt * dt);
    const Eigen::VectorXd r = basis.force(s, {}, sheave.at(60 * dt / 2.25, 60 / 2.25, 0)) +
                              m * (a * (1 / (2 * beta) - 1)) + c * (dt * (gamma / (2 * beta) - 1) * a);
    const Eigen::VectorXd q = keff.partialPivLu().solve(r);
    EXPECT_LT((nm.displacement() - q).norm(), 1e-12 * q.norm()) << "dt = " << dt;
    if (dt > 0.1) EXPECT_EQ(nm.stats().dense_solves, 1);
    else EXPECT_EQ(nm.stats().dense_solves, 0);
  }
}

// model.md check 2: a stationary string, e1 = 0, e2 = a sin(w t), has the steady midspan
// amplitude a sin(kL/2)/sin(kL), k = w / sqrt(P/rho). Started on the exact solution (its
// projection onto the sines), the integrated response must stay on it to 0.1 % at N = 16.
TEST(Newmark, StationaryStringFollowsExactSteadyForcedResponse) {
  const double amp = 4e-3;
  const double v = std::sqrt(kTension / kRho);
  for (double freq_hz : {0.6, 1.0, 2.0, 3.5}) {  // f1 = 1.47 Hz, f2 = 2.94 Hz: away from both
    const double w = 2 * pi * freq_hz, k = w / v;
    const int n = 16;
    const GalerkinBasis basis(n, kLength, kRho);
    // q_j'(0) = (2/L) int_0^L U_t(x, 0) sin(j pi x/L) dx, U_t = a w [sin(kx)/sin(kL) - x/L]
    // (Simpson's rule, 4000 intervals: error ~1e-12 of the integral).
    Eigen::VectorXd v0(n);
    const int cells = 4000;
    for (int j = 1; j <= n; ++j) {
      double sum = 0;
      for (int i = 0; i <= cells; ++i) {
        const double x = kLength * i / cells;
        const double weight = (i == 0 || i == cells) ? 1 : (i % 2 ? 4 : 2);
        sum += weight * amp * w * (std::sin(k * x) / std::sin(k * kLength) - x / kLength) *
               std::sin(j * pi * x / kLength);
      }
      v0(j - 1) = (2 / kLength) * sum * (kLength / cells) / 3;
    }
    const double dt = 1e-3;
    NewmarkIntegrator nm(basis, dt, 0.0);
    const SpanState s{0.0, 0.0, kTension};
    auto sheave = [&](double t) {
      return GrooveMotion{amp * std::sin(w * t), amp * w * std::cos(w * t), -amp * w * w * std::sin(w * t)};
    };
    nm.start(s, {}, sheave(0), Eigen::VectorXd::Zero(n), v0);
    double peak = 0;
    const long steps = std::lround(10.0 / freq_hz / dt);  // ten periods
    for (long i = 1; i <= steps; ++i) {
      const GrooveMotion e2 = sheave(i * dt);
      nm.step(s, {}, e2);
      peak = std::max(peak, std::abs(nm.modal_displacement_at_output_m() + 0.5 * e2.displacement_m));
    }
    const double exact = amp * std::abs(std::sin(k * kLength / 2) / std::sin(k * kLength));
    EXPECT_NEAR(peak / exact, 1.0, 1e-3) << "f = " << freq_hz << " Hz";
  }
}

}  // namespace
}  // namespace catenary::model
