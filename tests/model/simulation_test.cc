#include "catenary/model/simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "catenary/model/tension.h"
#include "paper.h"

namespace catenary::model {
namespace {

// Catenary 4# of the paper's fault case (section 4.1): b4 = 0.90, the sheave's measured 2nd
// harmonic 4.53 mm and the drum's 0.18 mm (Table 2), empty container, descending trip.
CatenaryCase paper_catenary4(double b = 0.90) {
  CatenaryCase c;
  c.hoist = testing::paper_hoist();
  c.trip = testing::paper_trip();
  c.speed = SpeedProfile::trapezoidal(c.trip);
  c.imbalance = b;
  c.payload_kg = 0;
  c.sheave = GrooveExcitation({{2, 4.53e-3, 0.0}});
  c.drum = GrooveExcitation({{2, 0.18e-3, 0.0}});
  return c;
}

// model.md check 4: halving dt, or doubling N, changes the predicted maximum amplitude by
// less than 1 % at the settings the service uses (N = 16, dt = 1 ms).
TEST(Simulation, MaximumAmplitudeHasConvergedAtServiceSettings) {
  SimulationSettings base;
  base.record_series = false;
  const CatenaryCase c = paper_catenary4();
  const SimulationResult r = simulate_trip(c, base);
  ASSERT_TRUE(r.ok) << r.message;
  SimulationSettings fine_dt = base;
  fine_dt.time_step_s = 0.5e-3;
  SimulationSettings more_modes = base;
  more_modes.mode_count = 32;
  const SimulationResult r_dt = simulate_trip(c, fine_dt);
  const SimulationResult r_n = simulate_trip(c, more_modes);
  ASSERT_TRUE(r_dt.ok && r_n.ok);
  EXPECT_NEAR(r_dt.max_abs_displacement_m / r.max_abs_displacement_m, 1.0, 0.01);
  EXPECT_NEAR(r_n.max_abs_displacement_m / r.max_abs_displacement_m, 1.0, 0.01);
}

TEST(Simulation, SeriesFollowTheTripAndTheTensionModel) {
  const CatenaryCase c = paper_catenary4();
  const SimulationResult r = simulate_trip(c, {});
  ASSERT_TRUE(r.ok) << r.message;
  const auto& s = r.series;
  ASSERT_EQ(s.t_s.size(), static_cast<size_t>(std::lround(c.speed.duration_s() / 1e-3)) + 1);
  // At cruise (t = 40 s) the tension is b4 P_A with a = 0; while accelerating downwards
  // (t = 5 s) it is lower by b4 m_t 0.75 / n1.
  const HoistParameters& h = c.hoist;
  const double l40 = c.speed.at(40).position_m;
  EXPECT_NEAR(s.tension_n[40000], 0.9 * mean_rope_tension_n(h, 0, l40, 0), 1e-6);
  const double l5 = c.speed.at(5).position_m;
  EXPECT_NEAR(s.tension_n[5000], 0.9 * mean_rope_tension_n(h, 0, l5, -0.75), 1e-6);
  EXPECT_LT(s.tension_n[5000], s.tension_n[40000]);
  // The maximum is where the series says it is.
  double peak = 0;
  for (double y : s.y_m) peak = std::max(peak, std::abs(y));
  EXPECT_DOUBLE_EQ(peak, r.max_abs_displacement_m);
  EXPECT_DOUBLE_EQ(std::abs(s.y_m[std::lround(r.time_of_max_s / 1e-3)]), peak);
}

TEST(Simulation, InvalidSettingsAreReportedNotThrown) {
  SimulationSettings st;
  st.time_step_s = 0;
  const SimulationResult r = simulate_trip(paper_catenary4(), st);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("time step"), std::string::npos);
  st = {};
  st.mode_count = 0;
  EXPECT_FALSE(simulate_trip(paper_catenary4(), st).ok);
}

TEST(Simulation, NoExcitationMeansNoVibration) {
  CatenaryCase c = paper_catenary4();
  c.sheave = {};
  c.drum = {};
  const SimulationResult r = simulate_trip(c, {});
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.max_abs_displacement_m, 0.0);
}

}  // namespace
}  // namespace catenary::model
