// The advisory computed with a prediction (service::predict with request.advisory, the
// model's speed envelope): its safe cruise speeds checked against the Newmark trip run here
// directly, on the paper's fault state and on a second hoist.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/simulation.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "catenary/service/prediction.h"
#include "../model/paper.h"
#include "../model/second_hoist.h"

namespace catenary::service {
namespace {

// A speed the independent run finds this far under every warning must be advised safe: the
// fast trip agrees with Newmark within 2 % of the maximum (tests/model/fast_trip_test.cc),
// and the envelope's band samples (even points plus the resonant b) can only find more than
// the independent grid, never less than 2 % under it; 0.7 leaves room for both.
constexpr double kSafeMargin = 0.7;

bool in_ranges(const std::vector<model::SpeedRange>& ranges, double c) {
  return std::any_of(ranges.begin(), ranges.end(),
                     [&](const model::SpeedRange& r) { return c >= r.from_m_per_s - 1e-9 && c <= r.to_m_per_s + 1e-9; });
}

// The worst Newmark amplitude of one catenary at cruise speed c and a load, over `points`
// b evenly across its band (the prediction's code is not used).
double newmark_worst_m(const PredictionRequest& r, const CatenaryPredictionInput& cat, double c, model::Load load,
                       int points) {
  model::CatenaryCase cc;
  cc.hoist = r.hoist;
  cc.trip = r.advisory->shape;
  cc.trip.cruise_speed_m_per_s = c;
  cc.speed = model::SpeedProfile::trapezoidal(cc.trip);
  cc.payload_kg = model::payload_kg(r.hoist, load);
  cc.drum = model::GrooveExcitation(r.drum);
  cc.sheave = model::GrooveExcitation(cat.sheave);
  model::SimulationSettings st = r.settings;
  st.record_series = false;
  double worst = 0;
  for (int i = 0; i < points; ++i) {
    cc.imbalance = cat.imbalance_min + (cat.imbalance_max - cat.imbalance_min) * i / std::max(points - 1, 1);
    const model::SimulationResult s = model::simulate_trip(cc, st);
    EXPECT_TRUE(s.ok) << s.message;
    worst = std::max(worst, s.max_abs_displacement_m);
  }
  return worst;
}

// True when Newmark puts every catenary under kSafeMargin of the amplitude warning and every
// adjacent pair under kSafeMargin of the collision warning at c, both loads.
bool newmark_clearly_safe(const PredictionRequest& r, double c) {
  const AdvisoryRequest& a = *r.advisory;
  for (model::Load load : {model::Load::kEmpty, model::Load::kFull}) {
    std::vector<double> amp;
    for (const auto& cat : r.catenaries) amp.push_back(newmark_worst_m(r, cat, c, load, 5));
    for (size_t k = 0; k < amp.size(); ++k) {
      if (amp[k] > kSafeMargin * a.amplitude_warning_m) return false;
      if (k + 1 < amp.size() && amp[k] + amp[k + 1] > kSafeMargin * a.collision_warning_fraction * a.clear_spacing_m)
        return false;
    }
  }
  return true;
}

// The paper's fault state (config/scenarios/paper-fault.json, Table 2): bands about
// b = 1.31, 0.89, 0.91, 0.90, the grooves of Table 2, the standard trip's shape.
PredictionRequest paper_fault_request() {
  PredictionRequest r;
  r.hoist = testing::paper_hoist();
  r.trip = testing::paper_trip();
  r.drum = {{1, 0.417e-3, 0.0}, {2, 0.18e-3, 0.785}};
  const double b[] = {1.31, 0.89, 0.91, 0.90};
  const double a1[] = {1.296e-3, 2.381e-3, 4.1e-3, 4.781e-3}, a2[] = {0.92e-3, 2.51e-3, 3.5e-3, 4.53e-3};
  for (int k = 0; k < 4; ++k)
    r.catenaries.push_back({k + 1, b[k] - 0.035, b[k] + 0.035, {{1, a1[k], 0.0}, {2, a2[k], 0.5 * k}}});
  r.band_points = 5;
  AdvisoryRequest a;
  a.shape = testing::paper_trip();
  a.creep_speed_m_per_s = 0.5;
  a.max_speed_m_per_s = 9.47;
  a.present_speed_m_per_s = 9.47;
  a.clear_spacing_m = 0.350;
  a.collision_warning_fraction = 0.6;
  a.amplitude_warning_m = 0.040;
  r.advisory = a;
  return r;
}

TEST(Advisory, PaperFaultStateExcludesFullSpeedAndKeepsASpeedNewmarkFindsSafe) {
  const PredictionRequest r = paper_fault_request();
  const PredictionResult p = predict(r);
  ASSERT_TRUE(p.ok) << p.message;
  ASSERT_TRUE(p.advisory);
  const model::SpeedEnvelope& e = *p.advisory;
  ASSERT_TRUE(e.ok) << e.message;
  // Every 0.1 m/s from creep to 9.47 (included), both loads.
  EXPECT_EQ(e.speeds_m_per_s.front(), 0.5);
  EXPECT_DOUBLE_EQ(e.speeds_m_per_s.back(), 9.47);
  EXPECT_EQ(e.rows.size(), 2 * e.speeds_m_per_s.size());
  EXPECT_FALSE(in_ranges(e.safe_speeds, 9.47));
  // The paper's collision at full speed, by Newmark directly at the b the advisory found worst.
  const auto& full = e.rows[2 * (e.speeds_m_per_s.size() - 1)];  // 9.47, empty
  size_t worst = 0;
  for (size_t k = 1; k < full.catenary_max_m.size(); ++k)
    if (full.catenary_max_m[k] > full.catenary_max_m[worst]) worst = k;
  PredictionRequest at = r;
  at.catenaries[worst].imbalance_min = at.catenaries[worst].imbalance_max = full.worst_imbalance[worst];
  EXPECT_GT(newmark_worst_m(at, at.catenaries[worst], 9.47, model::Load::kEmpty, 1), r.advisory->amplitude_warning_m);
  // 6 m/s (the reduced speed): Newmark puts everything well under the warnings.
  ASSERT_TRUE(newmark_clearly_safe(r, 6.0));
  EXPECT_TRUE(in_ranges(e.safe_speeds, 6.0));
  // Per rope, at the present speed: the b at which rope 4's f1 meets 2 f_rot is not safe.
  const double p_a = model::cruise_mean_tension_n(r.hoist, r.trip, model::payload_kg(r.hoist, model::Load::kEmpty));
  const double b_res = model::tension_for_frequency_n(1, 2 * model::rotation_frequency_hz(9.47, r.hoist.wheel_radius_m),
                                                      9.47, r.hoist.main_rope_density_kg_per_m, r.hoist.catenary_length_m) /
                       p_a;
  ASSERT_EQ(e.safe_imbalance.size(), 4u);
  for (const auto& [lo, hi] : e.safe_imbalance[3].ranges) EXPECT_FALSE(b_res >= lo && b_res <= hi) << lo << ".." << hi;
  EXPECT_FALSE(e.safe_imbalance[3].ranges.empty());  // b = 1 (equal tensions) is safe
}

// Six ropes, 62 m, 1.6 m wheels, 12 m/s: at b about 1 its f1 sits on the 1st harmonic at full
// speed, so full speed is excluded, and a lower speed Newmark finds safe is advised.
TEST(Advisory, SecondHoistAdvisesASpeedNewmarkFindsSafe) {
  PredictionRequest r;
  r.hoist = testing::second_hoist();
  r.trip = testing::second_trip();
  r.drum = testing::second_drum().harmonics();
  for (int k = 1; k <= 6; ++k) r.catenaries.push_back({k, 0.96, 1.04, testing::second_sheave().harmonics()});
  r.band_points = 3;
  AdvisoryRequest a;
  a.shape = testing::second_trip();
  a.creep_speed_m_per_s = 1.0;
  a.max_speed_m_per_s = 12.0;
  a.present_speed_m_per_s = 12.0;
  a.clear_spacing_m = 0.300;
  a.collision_warning_fraction = 0.6;
  a.amplitude_warning_m = 0.040;
  r.advisory = a;
  const PredictionResult p = predict(r);
  ASSERT_TRUE(p.ok) << p.message;
  ASSERT_TRUE(p.advisory && p.advisory->ok) << (p.advisory ? p.advisory->message : "no advisory");
  const model::SpeedEnvelope& e = *p.advisory;
  EXPECT_EQ(e.rows.front().catenary_max_m.size(), 6u);
  EXPECT_EQ(e.rows.front().pair_sum_m.size(), 5u);
  EXPECT_FALSE(in_ranges(e.safe_speeds, 12.0));
  // The first of a few candidate speeds that Newmark finds clearly safe must be advised.
  bool found = false;
  for (double c : {6.0, 4.0, 8.0, 3.0}) {
    if (!newmark_clearly_safe(r, c)) continue;
    found = true;
    EXPECT_TRUE(in_ranges(e.safe_speeds, c)) << c << " m/s";
    break;
  }
  EXPECT_TRUE(found) << "no candidate speed is clearly safe by Newmark: choose others";
}

}  // namespace
}  // namespace catenary::service
