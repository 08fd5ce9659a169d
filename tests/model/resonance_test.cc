#include "catenary/model/resonance.h"

#include <gtest/gtest.h>

#include "paper.h"

namespace catenary::model {
namespace {

TEST(Resonance, PaperSheavesTurnAt067HzWith134HzSecondHarmonic) {
  const auto& op = testing::paper_tables()["operating_point"];
  const double f_rot = rotation_frequency_hz(op["rope_speed_m_per_s_implied"], 2.25);
  // The paper quotes two significant figures: 0.67 and 1.34 Hz.
  EXPECT_NEAR(f_rot, double(op["sheave_rotation_hz"]), 0.005);
  EXPECT_NEAR(2 * f_rot, double(op["second_harmonic_hz"]), 0.005);
}

TEST(Resonance, PairsEachModeWithItsNearestHarmonic) {
  // Fig. 9(b) at b = 0.86: f1 = 1.334 and f2 = 2.668 Hz against harmonics of 0.67 Hz.
  const ResonanceMap map = resonance_map({1.334, 2.668, 4.002}, 0.67, 5);
  ASSERT_EQ(map.nearest_per_mode.size(), 3u);
  EXPECT_EQ(map.nearest_per_mode[0].harmonic, 2);
  EXPECT_EQ(map.nearest_per_mode[1].harmonic, 4);
  EXPECT_NEAR(map.nearest_per_mode[0].relative_margin, (1.334 - 1.34) / 1.34, 1e-12);
  EXPECT_EQ(map.pairs.size(), 15u);
  for (size_t i = 1; i < map.pairs.size(); ++i)
    EXPECT_LE(std::abs(map.pairs[i - 1].relative_margin), std::abs(map.pairs[i].relative_margin));
  EXPECT_TRUE(resonance_map({1.3}, 0.0).pairs.empty());
}

}  // namespace
}  // namespace catenary::model
