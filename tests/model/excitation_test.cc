#include "catenary/model/excitation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace catenary::model {
namespace {

// theta(t) of an accelerating wheel: theta = (c0 t + a t^2 / 2) / R.
struct Wheel {
  double c0 = 3.0, accel = 0.75, radius = 2.25;
  double theta(double t) const { return (c0 * t + 0.5 * accel * t * t) / radius; }
  double rate(double t) const { return (c0 + accel * t) / radius; }
};

TEST(Excitation, DerivativesMatchCentralDifferencesWhileTheSpeedChanges) {
  const GrooveExcitation e({{1, 1e-3, 0.2}, {2, 4.53e-3, -1.1}, {5, 0.3e-3, 2.0}});
  const Wheel w;
  const double h = 1e-4;
  for (double t : {0.5, 3.0, 7.7}) {
    auto disp = [&](double tt) { return e.at(w.theta(tt), w.rate(tt), w.accel / w.radius).displacement_m; };
    auto vel = [&](double tt) { return e.at(w.theta(tt), w.rate(tt), w.accel / w.radius).velocity_m_per_s; };
    const GrooveMotion m = e.at(w.theta(t), w.rate(t), w.accel / w.radius);
    EXPECT_NEAR(m.velocity_m_per_s, (disp(t + h) - disp(t - h)) / (2 * h), 1e-8);
    EXPECT_NEAR(m.accel_m_per_s2, (vel(t + h) - vel(t - h)) / (2 * h), 1e-7);
  }
}

TEST(Excitation, HarmonicsOfTheRotationAngle) {
  const GrooveExcitation e({{2, 3.5e-3, 0.0}});
  // One full turn (theta = 2 pi) brings two full periods of the 2nd harmonic back to 0.
  EXPECT_NEAR(e.at(M_PI / 4, 0, 0).displacement_m, 3.5e-3, 1e-15);
  EXPECT_NEAR(e.at(2 * M_PI, 0, 0).displacement_m, 0.0, 1e-15);
  EXPECT_EQ(e.max_order(), 2);
  EXPECT_TRUE(GrooveExcitation().empty());
}

}  // namespace
}  // namespace catenary::model
