#include "catenary/service/prediction.h"

#include <gtest/gtest.h>

#include <cmath>

#include "catenary/model/natural_frequencies.h"
#include "catenary/model/resonance.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "../model/paper.h"
#include "../model/second_hoist.h"

namespace catenary::service {
namespace {

// The fast trip against the Newmark trip (tests/model/fast_trip_test.cc).
constexpr double kTripTolerance = 0.02;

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

model::CatenaryCase newmark_case(const PredictionRequest& r, const CatenaryPredictionInput& cat, double b) {
  model::CatenaryCase cc;
  cc.hoist = r.hoist;
  cc.trip = r.trip;
  cc.speed = model::SpeedProfile::trapezoidal(r.trip);
  cc.payload_kg = r.payload_kg;
  cc.drum = model::GrooveExcitation(r.drum);
  cc.sheave = model::GrooveExcitation(cat.sheave);
  cc.imbalance = b;
  return cc;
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

// Every order present, not only 1..5: a 7th harmonic at the sheave puts f2 or f3 on 7 f_rot
// somewhere in a wide band, and that b is sampled.
TEST(Prediction, BandSamplesCoverEveryHarmonicOrderPresent) {
  PredictionRequest r = paper_request(0.5, 3.0);
  r.drum.clear();
  r.catenaries[0].sheave = {{7, 0.5e-3, 0.0}};
  const double c = r.trip.cruise_speed_m_per_s;
  const double f7 = 7 * model::rotation_frequency_hz(c, r.hoist.wheel_radius_m);
  int found = 0;
  for (double bi : band_samples(r, r.catenaries[0])) {
    for (int n = 1; n <= 5; ++n) {
      const double fn = model::exact_natural_frequency_hz(n, bi * cruise_p_a(r), c, r.hoist.main_rope_density_kg_per_m,
                                                          r.hoist.catenary_length_m);
      if (std::abs(fn - f7) < 1e-9 * f7) ++found;
    }
  }
  EXPECT_GE(found, 2);  // f2 and f3 meet 4.69 Hz between b = 0.5 and 3
}

// The prediction is the worst fast trip over the band, and that trip's own result; it is
// within the fast trip's tolerance of the Newmark trip there.
TEST(Prediction, IsTheWorstTripOverTheBand) {
  const PredictionRequest r = paper_request(0.86, 1.0);
  const PredictionResult p = predict(r);
  ASSERT_TRUE(p.ok) << p.message;
  ASSERT_EQ(p.catenaries.size(), 1u);
  const CatenaryPrediction& c = p.catenaries[0];
  std::string error;
  const auto samples = band_samples(r, r.catenaries[0]);
  const auto plan = model::TripPlan::make(r.hoist, r.trip, 0, model::GrooveExcitation(r.drum),
                                          model::GrooveExcitation(r.catenaries[0].sheave), {}, samples.front(),
                                          samples.back(), &error);
  ASSERT_TRUE(plan) << error;
  EXPECT_EQ(c.runs, int(samples.size()));
  for (double b : samples) EXPECT_LE(plan->run(b).max_abs_displacement_m, c.max_amplitude_m * (1 + 1e-9)) << "b = " << b;
  // The prediction's modes come from a table over the request, the plan's from its own: they
  // agree to the tables' 1e-8.
  EXPECT_NEAR(plan->run(c.imbalance_at_max).max_abs_displacement_m / c.max_amplitude_m, 1.0, 1e-6);
  model::SimulationSettings st;
  st.record_series = false;
  const model::SimulationResult ref = model::simulate_trip(newmark_case(r, r.catenaries[0], c.imbalance_at_max), st);
  EXPECT_NEAR(c.max_amplitude_m / ref.max_abs_displacement_m, 1.0, kTripTolerance);
  ASSERT_TRUE(c.dominant_hz);
  // The resonance is at the excitation (1.34 Hz) or at f1 (1.35-1.46 Hz over the band).
  EXPECT_GT(*c.dominant_hz, 1.33);
  EXPECT_LT(*c.dominant_hz, 1.47);
  EXPECT_EQ(c.trip_index, 0);
  EXPECT_EQ(c.trip.cruise_speed_m_per_s, r.trip.cruise_speed_m_per_s);
}

// Two profiles run: the standard trip empty and a slower one loaded. Each catenary reports
// the worst of both and which it was; that is the larger of the two single-trip predictions.
TEST(Prediction, SeveralTripsReportTheWorstProfile) {
  PredictionRequest r = paper_request(0.82, 1.0);
  model::TripProfile slow = r.trip;
  slow.cruise_speed_m_per_s = 7.0;
  r.trips = {{r.trip, 0.0, "standard empty", TripProfileSource::kStandard, model::Load::kEmpty},
             {slow, r.hoist.payload_mass_kg, "slow full", TripProfileSource::kObserved, model::Load::kFull}};
  const PredictionResult both = predict(r);
  ASSERT_TRUE(both.ok) << both.message;
  double single[2];
  for (int i = 0; i < 2; ++i) {
    PredictionRequest one = r;
    one.trips.clear();
    one.trip = r.trips[size_t(i)].trip;
    one.payload_kg = r.trips[size_t(i)].payload_kg;
    const PredictionResult p = predict(one);
    ASSERT_TRUE(p.ok) << p.message;
    single[i] = p.catenaries[0].max_amplitude_m;
  }
  const CatenaryPrediction& c = both.catenaries[0];
  const int worse = single[1] > single[0] ? 1 : 0;
  EXPECT_EQ(c.trip_index, worse);
  EXPECT_EQ(c.trip_name, r.trips[size_t(worse)].name);
  EXPECT_EQ(c.payload_kg, r.trips[size_t(worse)].payload_kg);
  EXPECT_NEAR(c.max_amplitude_m / single[worse], 1.0, 1e-6);
  EXPECT_EQ(c.runs, int(band_samples(r, r.catenaries[0], 0).size() + band_samples(r, r.catenaries[0], 1).size()));
}

// Six ropes on the invented hoist, each with its own band and sheave: every catenary is
// predicted, each within tolerance of the Newmark trip at the b it reports.
TEST(Prediction, SecondHoistPredictsEveryCatenary) {
  PredictionRequest r;
  r.hoist = testing::second_hoist();
  r.trip = testing::second_trip();
  r.drum = testing::second_drum().harmonics();
  for (int k = 1; k <= 6; ++k)
    r.catenaries.push_back({k, 0.85 + 0.04 * k, 0.95 + 0.04 * k, testing::second_sheave().harmonics()});
  r.band_points = 5;
  const PredictionResult p = predict(r);
  ASSERT_TRUE(p.ok) << p.message;
  ASSERT_EQ(p.catenaries.size(), 6u);
  model::SimulationSettings st;
  st.record_series = false;
  for (size_t i = 0; i < 6; ++i) {
    const CatenaryPrediction& c = p.catenaries[i];
    EXPECT_EQ(c.catenary, int(i) + 1);
    EXPECT_GE(c.imbalance_at_max, r.catenaries[i].imbalance_min);
    EXPECT_LE(c.imbalance_at_max, r.catenaries[i].imbalance_max);
    const auto ref = model::simulate_trip(newmark_case(r, r.catenaries[i], c.imbalance_at_max), st);
    EXPECT_NEAR(c.max_amplitude_m / ref.max_abs_displacement_m, 1.0, kTripTolerance) << "catenary " << c.catenary;
  }
}

TEST(Prediction, CriticalSpeedIsAFailureNotANumber) {
  PredictionRequest r = paper_request(0.001, 0.002);  // P/rho far below c^2
  const PredictionResult p = predict(r);
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.message.find("critical speed"), std::string::npos) << p.message;
}

}  // namespace
}  // namespace catenary::service
