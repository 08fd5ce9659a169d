#include "catenary/model/natural_frequencies.h"

#include <gtest/gtest.h>

#include <cmath>

#include "catenary/model/tension.h"
#include "paper.h"

namespace catenary::model {
namespace {

constexpr double kTension = 129.5e3;  // N, the empty container's mean tension (model.md)
constexpr double kRho = 7.86;
constexpr double kLength = 43.74;

double wave_speed() { return std::sqrt(kTension / kRho); }

// model.md check 1: Galerkin eigenfrequencies equal the exact ones for the lowest five
// modes at N = 16, to 0.01 % up to c = 0.1 sqrt(P/rho) and 0.2 % up to 0.5 sqrt(P/rho).
TEST(NaturalFrequencies, GalerkinMatchesExactTravellingStringAtHoistSpeeds) {
  for (double ratio : {0.0, 0.03, 0.07, 0.1}) {
    const double c = ratio * wave_speed();
    const auto galerkin = galerkin_natural_frequencies_hz(16, 5, kTension, c, kRho, kLength);
    ASSERT_EQ(galerkin.size(), 5u);
    for (int n = 1; n <= 5; ++n) {
      const double exact = exact_natural_frequency_hz(n, kTension, c, kRho, kLength);
      EXPECT_NEAR(galerkin[n - 1] / exact, 1.0, 1e-4) << "c/v = " << ratio << ", mode " << n;
    }
  }
}

TEST(NaturalFrequencies, GalerkinMatchesExactToTwoTenthsPercentUpToHalfCriticalSpeed) {
  for (double ratio : {0.2, 0.3, 0.4, 0.5}) {
    const double c = ratio * wave_speed();
    const auto galerkin = galerkin_natural_frequencies_hz(16, 5, kTension, c, kRho, kLength);
    for (int n = 1; n <= 5; ++n) {
      const double exact = exact_natural_frequency_hz(n, kTension, c, kRho, kLength);
      EXPECT_NEAR(galerkin[n - 1] / exact, 1.0, 2e-3) << "c/v = " << ratio << ", mode " << n;
    }
  }
}

TEST(NaturalFrequencies, StationaryStringHasHarmonicFrequencies) {
  // c = 0: f_n = n sqrt(P/rho) / (2L).
  const double f1 = wave_speed() / (2 * kLength);
  for (int n = 1; n <= 5; ++n) {
    EXPECT_NEAR(exact_natural_frequency_hz(n, kTension, 0.0, kRho, kLength), n * f1, 1e-12);
  }
}

// model.md check 5: as c^2 -> P/rho, f1 -> 0.
TEST(NaturalFrequencies, FirstFrequencyVanishesAtCriticalSpeed) {
  const double f1_rest = exact_natural_frequency_hz(1, kTension, 0.0, kRho, kLength);
  EXPECT_NEAR(exact_natural_frequency_hz(1, kTension, 0.999 * wave_speed(), kRho, kLength) / f1_rest,
              1 - 0.999 * 0.999, 1e-12);
  // Zero up to the rounding of c^2 against P/rho (a fused multiply-add leaves ~1e-16 of it).
  EXPECT_NEAR(exact_natural_frequency_hz(1, kTension, wave_speed(), kRho, kLength), 0.0, 1e-12 * f1_rest);
  // The Galerkin system decreases monotonically towards zero and has a zero root at c = v.
  double previous = f1_rest;
  for (double ratio : {0.6, 0.8, 0.9, 0.95, 0.99}) {
    const double f1 = galerkin_natural_frequencies_hz(16, 1, kTension, ratio * wave_speed(), kRho,
                                                      kLength)[0];
    EXPECT_LT(f1, previous) << "c/v = " << ratio;
    previous = f1;
  }
  EXPECT_LT(previous, 0.05 * f1_rest);
  const auto at_critical = galerkin_natural_frequencies_hz(16, 1, kTension, wave_speed(), kRho, kLength);
  EXPECT_LT(at_critical[0], 1e-6 * f1_rest);
}

// The paper's Fig. 9(b): f1 of catenary 4# (empty, cruise) against b4, within 2 %.
TEST(NaturalFrequencies, ReproducesPaperFigure9bWithinTwoPercent) {
  const HoistParameters hoist = testing::paper_hoist();
  const double cruise = testing::paper_tables()["operating_point"]["rope_speed_m_per_s_implied"];
  const auto& fig = testing::paper_tables()["fig9_catenary4_natural_frequency"];
  // Mean tension at cruise (a = 0) halfway down the shaft; it varies by ~0.1 % along the trip.
  const double p_a = mean_rope_tension_n(hoist, 0.0, 0.5 * hoist.hoisting_height_m, 0.0);
  for (size_t i = 0; i < fig["b"].size(); ++i) {
    const double b = fig["b"][i];
    const double paper_f1 = fig["f1_hz"][i];
    const double exact = exact_natural_frequency_hz(1, b * p_a, cruise, hoist.main_rope_density_kg_per_m,
                                                    hoist.catenary_length_m);
    const double galerkin = galerkin_natural_frequencies_hz(16, 1, b * p_a, cruise,
                                                            hoist.main_rope_density_kg_per_m,
                                                            hoist.catenary_length_m)[0];
    EXPECT_NEAR(exact / paper_f1, 1.0, 0.02) << "b = " << b;
    EXPECT_NEAR(galerkin / paper_f1, 1.0, 0.02) << "b = " << b;
  }
}

}  // namespace
}  // namespace catenary::model
