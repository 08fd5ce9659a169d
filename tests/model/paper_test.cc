// The paper's diagnosis, reproduced by the model: tension imbalance moves catenary 4#'s
// natural frequencies onto the sheave's excitation harmonics.
#include <gtest/gtest.h>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/simulation.h"
#include "catenary/model/tension.h"
#include "paper.h"

namespace catenary::model {
namespace {

double cruise_speed() {
  return testing::paper_tables()["operating_point"]["rope_speed_m_per_s_implied"];
}

// Section 4.2.1: at b4 = 0.86, f1 and f2 coincide with the 2nd and 4th harmonics. The exact
// formula puts f1 0.9 % above the paper's value (model.md), so "coincide" is within 1.5 %.
TEST(Paper, ImbalanceOf086PutsCatenary4OnTheSecondAndFourthHarmonics) {
  const HoistParameters h = testing::paper_hoist();
  const double p = 0.86 * mean_rope_tension_n(h, 0, 335, 0);
  const auto f = exact_natural_frequencies_hz(5, p, cruise_speed(), h.main_rope_density_kg_per_m,
                                              h.catenary_length_m);
  const ResonanceMap map = resonance_map(f, rotation_frequency_hz(cruise_speed(), h.wheel_radius_m));
  EXPECT_EQ(map.nearest_per_mode[0].harmonic, 2);
  EXPECT_LT(std::abs(map.nearest_per_mode[0].relative_margin), 0.015);
  EXPECT_EQ(map.nearest_per_mode[1].harmonic, 4);
  EXPECT_LT(std::abs(map.nearest_per_mode[1].relative_margin), 0.015);
}

// A loaded conveyance raises the tension and so the frequency: the paper measured 1.62-1.64 Hz
// main frequencies loaded (Table 1), with the same faulty equilibrator (b ~ 0.9 on ropes 2#-4#,
// section 4.1) and no resonance. f1 loaded at b = 0.9 must match them within 2 % and sit
// above the empty one.
TEST(Paper, FullLoadMovesFirstFrequencyAwayFromTheSecondHarmonic) {
  const HoistParameters h = testing::paper_hoist();
  const double b = 0.90;
  const double empty = exact_natural_frequency_hz(1, b * mean_rope_tension_n(h, 0, 335, 0), cruise_speed(),
                                                  h.main_rope_density_kg_per_m, h.catenary_length_m);
  const double full = exact_natural_frequency_hz(
      1, b * mean_rope_tension_n(h, h.payload_mass_kg, 335, 0), cruise_speed(),
      h.main_rope_density_kg_per_m, h.catenary_length_m);
  EXPECT_GT(full, empty);
  EXPECT_NEAR(full / 1.63, 1.0, 0.02);
}

// Section 4.2.1: going from b4 = 0.895 to b4 = 1 the maximum amplitude falls "magnificently"
// (201 mm to 53.6 mm in the paper, a factor 3.75). The paper's phases and other harmonics
// are not given, so only a fall by more than a factor 2 is asserted.
TEST(Paper, RestoringBalanceCollapsesCatenary4Amplitude) {
  auto run = [](double b) {
    CatenaryCase c;
    c.hoist = testing::paper_hoist();
    c.trip = testing::paper_trip();
    c.speed = SpeedProfile::trapezoidal(c.trip);
    c.imbalance = b;
    c.sheave = GrooveExcitation({{2, 4.53e-3, 0.0}});
    c.drum = GrooveExcitation({{2, 0.18e-3, 0.0}});
    SimulationSettings st;
    st.record_series = false;
    const SimulationResult r = simulate_trip(c, st);
    EXPECT_TRUE(r.ok);
    return r;
  };
  const SimulationResult imbalanced = run(0.895), balanced = run(1.0);
  EXPECT_GT(imbalanced.max_abs_displacement_m, 2 * balanced.max_abs_displacement_m);
  // The resonant response is at the excitation or the natural frequency: 1.34-1.39 Hz
  // (the paper's simulated 1.37 Hz, measured 1.35-1.38 Hz).
  ASSERT_TRUE(imbalanced.dominant_frequency_hz);
  EXPECT_GT(*imbalanced.dominant_frequency_hz, 1.33);
  EXPECT_LT(*imbalanced.dominant_frequency_hz, 1.39);
}

}  // namespace
}  // namespace catenary::model
