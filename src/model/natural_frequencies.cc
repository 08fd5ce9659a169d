#include "catenary/model/natural_frequencies.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "catenary/model/galerkin.h"

namespace catenary::model {

double exact_natural_frequency_hz(int mode, double tension, double speed, double rho,
                                  double length) {
  return exact_circular_frequency_rad_per_s(mode, tension, speed, rho, length) /
         (2 * std::numbers::pi);
}

double tension_for_frequency_n(int n, double f_hz, double c, double rho, double length) {
  const double h = length * f_hz / n;
  const double u = h + std::sqrt(h * h + c * c);
  return rho * u * u;
}

std::vector<double> exact_natural_frequencies_hz(int count, double tension, double speed,
                                                 double rho, double length) {
  std::vector<double> f;
  for (int n = 1; n <= count; ++n) f.push_back(exact_natural_frequency_hz(n, tension, speed, rho, length));
  return f;
}

std::vector<double> galerkin_natural_frequencies_hz(int mode_count, int count, double tension,
                                                    double speed, double rho, double length) {
  const GalerkinBasis basis(mode_count, length, rho);
  const SpanState s{speed, 0.0, tension};
  const int n = mode_count;
  const double m = basis.modal_mass_kg();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  a.topRightCorner(n, n).setIdentity();
  a.bottomLeftCorner(n, n) = -basis.stiffness(s) / m;
  a.bottomRightCorner(n, n) = -basis.damping(s, 0.0) / m;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(a, /*computeEigenvectors=*/false);
  // Eigenvalues come in pairs +-i w; keep one of each (w >= 0). A double root at 0 (critical
  // speed) gives two zeros, of which one is kept per pair.
  std::vector<double> w;
  for (const auto& lambda : solver.eigenvalues()) {
    if (lambda.imag() > 0) w.push_back(lambda.imag());
  }
  std::sort(w.begin(), w.end());
  const int zeros = n - static_cast<int>(w.size());  // pairs that collapsed onto the real axis
  std::vector<double> f(static_cast<size_t>(std::max(0, zeros)), 0.0);
  for (double wi : w) f.push_back(wi / (2 * std::numbers::pi));
  f.resize(static_cast<size_t>(std::min<int>(count, static_cast<int>(f.size()))));
  return f;
}

}  // namespace catenary::model
