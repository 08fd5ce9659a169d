#include "catenary/model/gyroscopic_modes.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <numbers>

#include "catenary/model/galerkin.h"
#include "catenary/model/natural_frequencies.h"

namespace catenary::model {
namespace {

using cd = std::complex<double>;
constexpr double kTension = 116.5e3;  // N, b = 0.9 of the paper's empty P_A
constexpr double kRho = 7.86;
constexpr double kLength = 43.74;
constexpr double kSpeed = 9.47;

TEST(GyroscopicModes, UndampedFrequenciesAreTheGalerkinEigenvalues) {
  const SpanScales s = span_scales(kLength, kRho, kTension, kSpeed);
  std::string error;
  const auto modes = solve_normalized_modes(16, s.gyroscopic, 0.0, &error);
  ASSERT_TRUE(modes) << error;
  const auto reference = galerkin_natural_frequencies_hz(16, 16, kTension, kSpeed, kRho, kLength);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(modes->mu(k).real(), 0.0, 1e-13);
    // Two eigen-solvers of one matrix agree to rounding (relative 1e-12).
    EXPECT_NEAR(modes->mu(k).imag() * s.omega0_rad_per_s / (2 * std::numbers::pi) / reference[size_t(k)], 1.0, 1e-12);
  }
}

// Right and left vectors are biorthogonal and complete: z = 2 Re R L z for any real z, and
// A r_k = mu_k r_k; damped too.
TEST(GyroscopicModes, VectorsAreEigenvectorsAndABiorthogonalBasis) {
  for (double zeta : {0.0, 0.04}) {
    for (double eps : {0.0, 0.094, -0.3}) {
      std::string error;
      const auto m = solve_normalized_modes(12, eps, zeta, &error);
      ASSERT_TRUE(m) << error;
      EXPECT_LT((m->left * m->right - Eigen::MatrixXcd::Identity(12, 12)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((m->left * m->right.conjugate()).cwiseAbs().maxCoeff(), 1e-12);
      const Eigen::VectorXd z = Eigen::VectorXd::LinSpaced(24, -1.0, 2.0).array().sin();
      EXPECT_LT((2 * (m->right * (m->left * z)).real() - z).norm(), 1e-12 * z.norm());
      // A(eps) assembled from its definition in the header.
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(24, 24);
      const GalerkinBasis basis(12, kLength, kRho);
      const double zp = zeta / std::sqrt(1 + std::pow(std::numbers::pi * eps / 4, 2));
      for (int j = 1; j <= 12; ++j) {
        a(j - 1, 12 + j - 1) = j;
        a(12 + j - 1, j - 1) = -j;
        a(12 + j - 1, 12 + j - 1) = -2 * zp * j;
        for (int i = 1; i <= 12; ++i) a(12 + j - 1, 12 + i - 1) -= eps * basis.gyroscopic()(j - 1, i - 1);
      }
      const Eigen::MatrixXcd residual = a.cast<cd>() * m->right - m->right * m->mu.asDiagonal();
      EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-11) << "zeta " << zeta << " eps " << eps;
      for (int k = 0; k < 12; ++k) {
        EXPECT_GT(m->mu(k).imag(), 0);
        EXPECT_GT(m->right(k, k).real(), 0);  // the gauge
        EXPECT_NEAR(m->right(k, k).imag(), 0.0, 1e-14);
      }
    }
  }
}

// The scaled state z = (sqrt(m) j omega0 q, sqrt(m) q') and back.
TEST(GyroscopicModes, PhysicalStateRoundTrips) {
  const SpanScales s = span_scales(kLength, kRho, kTension, kSpeed);
  std::string error;
  const auto m = solve_normalized_modes(16, s.gyroscopic, 0.02, &error);
  ASSERT_TRUE(m);
  Eigen::VectorXd q(16), v(16), q2, v2;
  for (int j = 0; j < 16; ++j) q(j) = 0.1 / ((j + 1) * (j + 1)), v(j) = std::cos(j);
  physical_state(*m, s, modal_state(*m, s, q, v), &q2, &v2);
  EXPECT_LT((q2 - q).norm(), 1e-13 * q.norm());
  EXPECT_LT((v2 - v).norm(), 1e-13 * v.norm());
}

// The table reproduces exact solutions anywhere in its range (up to each mode's phase, which
// the table chooses smoothly): eigenvalues to 1e-10 of themselves, unit vectors to 1e-8.
TEST(GyroscopicModes, TableInterpolatesExactSolutionsAcrossItsRange) {
  for (double zeta : {0.0, 0.03}) {
    std::string error;
    const auto t = ModeTable::build(16, zeta, 0.5, 0.0, 0.13, &error);
    ASSERT_TRUE(t) << error;
    for (int i = 0; i <= 20; ++i) {
      const double eps = 0.13 * i / 20.0;
      const NormalizedModes m = t->modes(eps);
      auto exact = solve_normalized_modes(16, eps, zeta, &error);
      ASSERT_TRUE(exact);
      for (int k = 0; k < 16; ++k) {
        EXPECT_NEAR(std::abs(m.mu(k) / exact->mu(k) - 1.0), 0.0, 1e-10);
        const cd overlap = exact->right.col(k).dot(m.right.col(k));
        const cd phase = overlap / std::abs(overlap);
        EXPECT_LT((m.right.col(k) - phase * exact->right.col(k)).cwiseAbs().maxCoeff(), 1e-8);
      }
      EXPECT_LT((m.left * m.right - Eigen::MatrixXcd::Identity(16, 16)).cwiseAbs().maxCoeff(), 1e-7);
      ModalCoefficients c;
      t->coefficients(eps, &c);
      const ModalCoefficients d = modal_coefficients(m, 0.5);
      EXPECT_LT((c.output - d.output).cwiseAbs().maxCoeff(), 1e-8);
      EXPECT_LT((c.sheave - d.sheave).cwiseAbs().maxCoeff(), 1e-8);
    }
  }
}

}  // namespace
}  // namespace catenary::model
