#include "catenary/model/tension.h"

#include <gtest/gtest.h>

#include "paper.h"

namespace catenary::model {
namespace {

// docs/model.md: with Table 3, the empty container at constant speed gives P_A ~ 129.5 kN.
TEST(Tension, EmptyContainerAtConstantSpeedCarriesAbout129kNPerRope) {
  const HoistParameters h = testing::paper_hoist();
  for (double l : {0.0, 335.0, 670.0}) {
    EXPECT_NEAR(mean_rope_tension_n(h, 0.0, l, 0.0) / 129.5e3, 1.0, 2e-3) << "l = " << l;
  }
}

TEST(Tension, AccelerationLoadsAllMassButTheSheaveWeight) {
  const HoistParameters h = testing::paper_hoist();
  const double m_t = equivalent_mass_kg(h, h.payload_mass_kg, 100.0);
  // dP_A/da = m_t / n1, and at a = -g only the sheave's -m_er g / n1 is left.
  EXPECT_NEAR(mean_rope_tension_n(h, h.payload_mass_kg, 100, 0.75) -
                  mean_rope_tension_n(h, h.payload_mass_kg, 100, 0.0),
              m_t * 0.75 / 4, 1e-6);
  EXPECT_NEAR(mean_rope_tension_n(h, 0.0, 100, -h.gravity_m_per_s2),
              -h.sheave_equivalent_mass_kg * h.gravity_m_per_s2 / 4, 1e-6);
}

TEST(Tension, HangingLengthGrowsAsTheConveyanceDescends) {
  HoistParameters h = testing::paper_hoist();
  h.hanging_length_at_top_m = 5;
  const TripProfile down = testing::paper_trip();
  TripProfile up = down;
  up.direction = TripDirection::kAscending;
  EXPECT_DOUBLE_EQ(hanging_length_m(h, down, 100), 105);
  EXPECT_DOUBLE_EQ(hanging_length_m(h, up, -100), 575);
  EXPECT_DOUBLE_EQ(payload_kg(h, Load::kFull), 19200);
  EXPECT_DOUBLE_EQ(payload_kg(h, Load::kEmpty), 0);
}

}  // namespace
}  // namespace catenary::model
