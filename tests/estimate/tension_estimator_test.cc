#include "catenary/estimate/tension_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "catenary/estimate/load_state.h"
#include "trip_pressures.h"

namespace catenary::estimate {
namespace {

TensionOptions paper_options(double tau_s = 2.0) {
  TensionOptions o;
  o.cylinders.assign(4, {testing::kPaperAreaM2, 0.0});
  o.smoothing_time_constant_s = tau_s;
  return o;
}

void push_series(TensionEstimator& est, const testing::PressureSeries& s) {
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    for (std::size_t k = 0; k < s.p_mpa[i].size(); ++k)
      est.push_pressure(k, s.t_s[i] + 1e-4 * double(k), 0.0, std::span(&s.p_mpa[i][k], 1));
}

// interface.md: the empty container's 129.5 kN per rope reads about 6.44 MPa on 0.0201 m^2.
TEST(TensionEstimator, PressureTimesAreaIsTension) {
  EXPECT_NEAR(tension_from_pressure_n({0.0201, 0.0}, 6.44), 129.5e3, 0.001 * 129.5e3);
  EXPECT_DOUBLE_EQ(tension_from_pressure_n({0.01, 500.0}, 2.0), 2e4 + 500);
}

// The paper's imbalance (section 4.1) at cruise with 0.01 MPa noise: b_k and the mean come
// back. After smoothing over tau = 2 s at 50 Hz the noise on T_k is 0.01/sqrt(2 tau 50) MPa,
// 0.02 % of 6.4 MPa, so 0.2 % is a wide margin; sum b_k = n holds by construction.
TEST(TensionEstimator, ImbalanceCoefficientsOfThePaperComeBack) {
  const std::vector<double> b{1.31, 0.89, 0.91, 0.89};
  TensionEstimator est(paper_options());
  ASSERT_TRUE(paper_options().problems().empty());
  // Cruise of the paper's trip: 15 .. 65 s.
  auto s = testing::trip_pressures(b, 65, 50, 0.01, 3);
  push_series(est, s);
  const TensionEstimate e = est.estimate();
  ASSERT_TRUE(e.valid) << e.reason;
  const auto profile = model::SpeedProfile::trapezoidal(testing::paper_trip_profile());
  const double pa = testing::paper_mean_tension_n(profile, 64.9, 0);
  EXPECT_NEAR(e.mean_tension_n / pa, 1.0, 0.002);
  double sum = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(e.imbalance[k], b[k], 0.002) << k;
    EXPECT_NEAR(e.tension_n[k] / (b[k] * pa), 1.0, 0.002) << k;
    sum += e.imbalance[k];
  }
  EXPECT_NEAR(sum, 4.0, 1e-12);
  EXPECT_NEAR(e.total_tension_n, 4 * e.mean_tension_n, 1e-6);
}

// b_4 swinging between 0.82 and 0.92 (period 30 s; rope 1 takes up the difference): the band
// over the 60 s window is that range. The tau = 0.2 s low-pass attenuates a 30 s swing by
// 1 - 1/sqrt(1 + (2 pi 0.2/30)^2) = 0.09 % and lags it by 0.2 s: 0.002 covers both and the noise.
TEST(TensionEstimator, ImbalanceBandCoversTheFluctuation) {
  TensionEstimator est(paper_options(0.2));
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.005);
  const double pa = 6.44;
  for (int i = 0; i < 50 * 90; ++i) {
    const double t = i / 50.0;
    const double b4 = 0.87 + 0.05 * std::sin(2 * std::numbers::pi * t / 30);
    const std::vector<double> b{4.0 - 1.0 - 1.0 - b4, 1.0, 1.0, b4};
    for (std::size_t k = 0; k < 4; ++k) {
      const double p = b[k] * pa + noise(rng);
      est.push_pressure(k, t, 0.0, std::span(&p, 1));
    }
  }
  const TensionEstimate e = est.estimate();
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_NEAR(e.imbalance_min[3], 0.82, 0.002);
  EXPECT_NEAR(e.imbalance_max[3], 0.92, 0.002);
  EXPECT_NEAR(e.band_covered_s, 60, 0.2);
}

TEST(TensionEstimator, StaleOrMissingCylindersAndBadSamplesGiveReasons) {
  TensionEstimator est(paper_options());
  const std::vector<double> p{6.4, 6.4, NAN};
  EXPECT_FALSE(est.estimate().valid);
  for (std::size_t k = 0; k < 3; ++k) est.push_pressure(k, 0, 0.1, p);
  TensionEstimate e = est.estimate();
  EXPECT_FALSE(e.valid);
  EXPECT_NE(e.reason.find("cylinder 4"), std::string::npos);
  est.push_pressure(3, 0, 0.1, p);
  EXPECT_TRUE(est.estimate().valid);
  est.push_pressure(0, 10, 0.1, p);  // cylinders 2-4 now 9.9 s behind
  e = est.estimate();
  EXPECT_FALSE(e.valid);
  EXPECT_NE(e.reason.find("stale"), std::string::npos);
  const PushResult r = est.push_pressure(7, 0, 0.1, p);
  EXPECT_EQ(r.refused, 3u);
  EXPECT_NE(r.reason.find("cylinder 8"), std::string::npos);
  EXPECT_FALSE(TensionOptions{}.problems().empty());
}

TEST(LoadState, PayloadStreamDecidesAtHalfTheRatedPayload) {
  const auto h = testing::paper_hoist();
  EXPECT_EQ(load_from_payload(h, 19200).load, model::Load::kFull);
  EXPECT_EQ(load_from_payload(h, 1000).load, model::Load::kEmpty);
  EXPECT_EQ(load_from_payload(h, 1000).source, LoadSource::kPayloadStream);
  EXPECT_FALSE(load_from_payload(h, NAN).valid);
}

// Without payload: the measured total tension (from the estimator, noisy pressures) is
// nearer the mass model's empty or full value; 19.2 t is 29 % of the empty hoist's load,
// far beyond any noise. Not decided while accelerating.
TEST(LoadState, TotalTensionAgainstTheMassModelTellsEmptyFromFull) {
  const auto h = testing::paper_hoist();
  for (double payload : {0.0, 19200.0}) {
    TensionEstimator est(paper_options());
    push_series(est, testing::trip_pressures({1.31, 0.89, 0.91, 0.89}, 40, 50, 0.01, 9, payload));
    const TensionEstimate e = est.estimate();
    ASSERT_TRUE(e.valid);
    const LoadStateEstimate l = load_from_tension(h, e.total_tension_n, OperatingState::kSteady, 335);
    ASSERT_TRUE(l.valid) << l.reason;
    EXPECT_EQ(l.source, LoadSource::kTension);
    EXPECT_EQ(l.load, payload > 0 ? model::Load::kFull : model::Load::kEmpty);
    EXPECT_EQ(load_from_tension(h, e.total_tension_n, OperatingState::kSteady).load, l.load);
    EXPECT_FALSE(load_from_tension(h, e.total_tension_n, OperatingState::kAccelerating).valid);
  }
}

}  // namespace
}  // namespace catenary::estimate
