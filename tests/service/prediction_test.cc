#include "catenary/service/prediction.h"

#include <gtest/gtest.h>

#include <cmath>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "../model/paper.h"

namespace catenary::service {
namespace {

PredictionRequest paper_request(double b_min, double b_max) {
  PredictionRequest r;
  r.hoist = testing::paper_hoist();
  r.trip = testing::paper_trip();
  r.drum = {{2, 0.18e-3, 0.0}};
  r.catenaries.push_back({4, b_min, b_max, {{2, 4.53e-3, 0.0}}});
  r.band_points = 3;
  return r;
}

double cruise_p_a(const PredictionRequest& r) {
  return model::mean_rope_tension_n(r.hoist, r.payload_kg, 0.5 * r.trip.distance_m, 0.0);
}

// An even grid can step over the resonance; the band samples must include the b at which
// f1 equals the 2nd harmonic exactly (model.md: f1 = (P/rho - c^2) / (2 L sqrt(P/rho))).
TEST(Prediction, BandSamplesIncludeTheResonantImbalance) {
  const PredictionRequest r = paper_request(0.80, 0.95);
  const auto b = band_samples(r, r.catenaries[0]);
  const double c = r.trip.cruise_speed_m_per_s;
  const double f2x = 2 * model::rotation_frequency_hz(c, r.hoist.wheel_radius_m);
  bool found = false;
  for (double bi : b) {
    EXPECT_GE(bi, 0.80);
    EXPECT_LE(bi, 0.95);
    const double f1 = model::exact_natural_frequency_hz(1, bi * cruise_p_a(r), c, r.hoist.main_rope_density_kg_per_m,
                                                        r.hoist.catenary_length_m);
    if (std::abs(f1 - f2x) < 1e-9 * f2x) found = true;
  }
  EXPECT_TRUE(found);
  EXPECT_GE(b.size(), 4u);  // 3 even points and at least the resonant one
}

// The prediction is the worst trip over the band, and it is that trip's own result.
TEST(Prediction, IsTheWorstTripOverTheBand) {
  const PredictionRequest r = paper_request(0.86, 1.0);
  const PredictionResult p = predict(r);
  ASSERT_TRUE(p.ok) << p.message;
  ASSERT_EQ(p.catenaries.size(), 1u);
  const CatenaryPrediction& c = p.catenaries[0];
  model::CatenaryCase cc;
  cc.hoist = r.hoist;
  cc.trip = r.trip;
  cc.speed = model::SpeedProfile::trapezoidal(r.trip);
  cc.drum = model::GrooveExcitation(r.drum);
  cc.sheave = model::GrooveExcitation(r.catenaries[0].sheave);
  model::SimulationSettings st;
  st.record_series = false;
  for (double b : band_samples(r, r.catenaries[0])) {
    cc.imbalance = b;
    EXPECT_LE(model::simulate_trip(cc, st).max_abs_displacement_m, c.max_amplitude_m) << "b = " << b;
  }
  cc.imbalance = c.imbalance_at_max;
  EXPECT_DOUBLE_EQ(model::simulate_trip(cc, st).max_abs_displacement_m, c.max_amplitude_m);
}

TEST(Prediction, CriticalSpeedIsAFailureNotANumber) {
  PredictionRequest r = paper_request(0.001, 0.002);  // P/rho far below c^2
  const PredictionResult p = predict(r);
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.message.find("critical speed"), std::string::npos) << p.message;
}

}  // namespace
}  // namespace catenary::service
