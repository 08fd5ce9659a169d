#include "catenary/model/galerkin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

namespace catenary::model {
namespace {

using std::numbers::pi;
constexpr double kLength = 43.74;
constexpr double kRho = 7.86;

// Simpson's rule on [0, L] with 2000 intervals (error ~1e-13 for these smooth integrands).
double integrate(const std::function<double(double)>& f) {
  const int cells = 2000;
  double sum = 0;
  for (int i = 0; i <= cells; ++i) {
    const double w = (i == 0 || i == cells) ? 1 : (i % 2 ? 4 : 2);
    sum += w * f(kLength * i / cells);
  }
  return sum * (kLength / cells) / 3;
}

TEST(Galerkin, GyroscopicMatrixIsTheProjectionOfTheConvectiveTerm) {
  // G_ij = (j pi / L) int_0^L cos(j pi x/L) sin(i pi x/L) dx: the Galerkin image of y_x.
  const GalerkinBasis basis(8, kLength, kRho);
  for (int i = 1; i <= 8; ++i) {
    for (int j = 1; j <= 8; ++j) {
      const double projected = (j * pi / kLength) * integrate([&](double x) {
        return std::cos(j * pi * x / kLength) * std::sin(i * pi * x / kLength);
      });
      EXPECT_NEAR(basis.gyroscopic()(i - 1, j - 1), projected, 1e-9) << i << "," << j;
    }
  }
  EXPECT_LT((basis.gyroscopic() + basis.gyroscopic().transpose()).norm(), 1e-15);
}

TEST(Galerkin, ForceIsTheProjectionOfTheBoundaryMotionResidual) {
  // F_i = -rho int_0^L (W_tt + 2c W_xt + c' W_x) sin(i pi x/L) dx, W = e1 + (e2 - e1) x/L.
  const GalerkinBasis basis(10, kLength, kRho);
  const SpanState s{9.47, -0.75, 120e3};
  const GrooveMotion e1{0.4e-3, 3e-3, -0.02}, e2{-4e-3, 0.03, 0.25};
  const Eigen::VectorXd f = basis.force(s, e1, e2);
  for (int i = 1; i <= 10; ++i) {
    const double projected = -kRho * integrate([&](double x) {
      const double w_tt = e1.accel_m_per_s2 + (e2.accel_m_per_s2 - e1.accel_m_per_s2) * x / kLength;
      const double w_xt = (e2.velocity_m_per_s - e1.velocity_m_per_s) / kLength;
      const double w_x = (e2.displacement_m - e1.displacement_m) / kLength;
      return (w_tt + 2 * s.speed_m_per_s * w_xt + s.accel_m_per_s2 * w_x) *
             std::sin(i * pi * x / kLength);
    });
    EXPECT_NEAR(f(i - 1), projected, 1e-9 * std::abs(projected) + 1e-12) << "i = " << i;
  }
}

TEST(Galerkin, DisplacementAddsTheBoundaryInterpolant) {
  const GalerkinBasis basis(4, kLength, kRho);
  Eigen::VectorXd q(4);
  q << 1e-2, 0, -3e-3, 0;
  // Midspan: sin(pi/2) = 1, sin(3 pi/2) = -1.
  EXPECT_NEAR(basis.displacement_m(q, kLength / 2, 1e-3, 3e-3), 1e-2 + 3e-3 + 2e-3, 1e-15);
  EXPECT_NEAR(basis.displacement_m(q, 0, 1e-3, 3e-3), 1e-3, 1e-15);
  EXPECT_NEAR(basis.displacement_m(q, kLength, 1e-3, 3e-3), 3e-3, 1e-15);
}

}  // namespace
}  // namespace catenary::model
