#include "catenary/service/estimator_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "catenary/model/natural_frequencies.h"
#include "catenary/wire/topic_map.h"
#include "hoist_configs.h"

namespace catenary::service {
namespace {

constexpr double kT0 = 1765650000.0;
constexpr double kPi = std::numbers::pi;

// A hoist cruising at constant speed c: speed at 50 Hz, every sheave's groove e(theta) =
// a1 sin(theta) + a2_k sin(2 theta), theta = c t / R, at 500 Hz, and cylinder k at about p_k
// MPa, fed through the ingestor as a gateway would send them (0.1 s blocks).
struct Cruise {
  const config::MonitorConfig& config;
  double c_m_per_s;
  std::vector<double> a2_mm;       // per sheave
  std::vector<double> pressure_mpa;
  bool with_speed = true;

  wire::TopicMap topics = *wire::TopicMap::build(config.topics, nullptr);
  ingest::Ingestor ingestor{topics.conversions(), config.buffers};
  EstimatorSet set{config};

  void push(ingest::ChannelId id, double t0, double dt, const std::vector<double>& v) {
    const wire::Route* r = topics.find(id);
    ASSERT_NE(r, nullptr);
    ingest::SampleBlock b;
    b.t0_s = t0;
    b.dt_s = dt;
    for (double x : v) b.values.push_back(x);
    const ingest::PushOutcome o = ingestor.push(r->slot, b, t0 + 0.1);
    ASSERT_TRUE(o.accepted);
    set.feed(id, ingestor.buffer(r->slot), o.samples, config.health.of(id.kind));
  }

  const Estimates& run(double seconds) {
    const double radius = config.hoist.parameters.wheel_radius_m;
    const int n = config.hoist.rope_count();
    for (int b = 0; b * 0.1 < seconds - 1e-9; ++b) {
      const double t0 = kT0 + 0.1 * b;
      if (with_speed) push({ingest::ChannelKind::kWinderSpeed, 0}, t0, 0.02, std::vector<double>(5, c_m_per_s));
      for (int k = 1; k <= n; ++k) {
        std::vector<double> e(50);
        for (int i = 0; i < 50; ++i) {
          const double theta = c_m_per_s * (t0 + 0.002 * i - kT0) / radius;
          e[size_t(i)] = 0.5 * std::sin(theta + 0.2) + a2_mm[size_t(k - 1)] * std::sin(2 * theta - 1.0);
        }
        push({ingest::ChannelKind::kSheaveDeflection, k}, t0, 0.002, e);
        // A common 0.1 % swing (a real pressure is never constant: a constant one reads as a
        // stuck sensor); it scales every rope alike, so b_k stays p_k / mean p.
        std::vector<double> p(5);
        for (int i = 0; i < 5; ++i)
          p[size_t(i)] = pressure_mpa[size_t(k - 1)] * (1 + 1e-3 * std::sin(2 * kPi * 0.3 * (t0 + 0.02 * i - kT0)));
        push({ingest::ChannelKind::kEqualizerPressure, k}, t0, 0.02, p);
      }
    }
    return set.refresh(kT0 + seconds, ingestor);
  }
};

// f1 of a travelling string, T / rho against c^2 (docs/model.md "Natural frequencies").
double exact_f1_hz(double tension_n, double rho, double length_m, double c) {
  const double w2 = tension_n / rho;
  return (w2 - c * c) / (2 * length_m * std::sqrt(w2));
}

void expect_cruise_estimates(const config::MonitorConfig& config, double c, const std::vector<double>& a2,
                             const std::vector<double>& p) {
  Cruise cruise{config, c, a2, p};
  const Estimates& e = cruise.run(30);
  EXPECT_EQ(e.operating_state, alarm::OperatingState::kSteady);
  const auto& h = config.hoist.parameters;
  const int n = config.hoist.rope_count();
  double mean_p = 0;
  for (double x : p) mean_p += x / n;
  ASSERT_TRUE(e.tension.valid) << e.tension.reason;
  ASSERT_TRUE(e.modal.valid) << e.modal.reason;
  ASSERT_EQ(e.modal.catenaries.size(), size_t(n));
  for (int k = 1; k <= n; ++k) {
    const size_t i = size_t(k - 1);
    ASSERT_TRUE(e.sheaves[i].valid) << e.sheaves[i].reason;
    // Noise-free harmonics at the measured angle: the fit is exact to rounding and the
    // angle's integration (trapezoid of a constant speed: exact); 0.5 % allows for the
    // window's edges.
    EXPECT_NEAR(e.sheaves[i].harmonics[1].amplitude_mm / a2[i], 1.0, 0.005) << "sheave " << k;
    // b_k = p_k / mean p (constant pressures: the smoothing has converged).
    EXPECT_NEAR(e.tension.imbalance[i], p[i] / mean_p, 1e-9) << "rope " << k;
    // The catenary's f1 from its own tension and the cruise speed.
    const double tension = e.tension.tension_n[i];
    EXPECT_NEAR(e.modal.catenaries[i].natural_hz[0],
                exact_f1_hz(tension, h.main_rope_density_kg_per_m, h.catenary_length_m, c), 1e-9);
  }
  EXPECT_NEAR(e.rotation.rotation_hz, c / (2 * kPi * h.wheel_radius_m), 1e-9);
}

TEST(EstimatorSet, PapersHoistAtCruise) {
  const config::MonitorConfig config = testing::paper_monitor_config();
  expect_cruise_estimates(config, 9.47, {0.3, 1.5, 2.5, 4.53}, {6.44, 6.44, 6.9, 5.6});
}

TEST(EstimatorSet, SecondHoistAtAReducedSpeed) {
  const config::MonitorConfig config = testing::second_hoist_monitor_config();
  ASSERT_EQ(config.hoist.rope_count(), 6);
  expect_cruise_estimates(config, 7.0, {0.2, 0.4, 0.8, 1.6, 2.4, 3.0}, {8.0, 8.2, 7.9, 7.4, 8.6, 8.1});
}

TEST(EstimatorSet, WithoutSpeedTheRotationComesFromTheGrooves) {
  const config::MonitorConfig config = testing::second_hoist_monitor_config();
  Cruise cruise{config, 7.0, {0.2, 0.4, 0.8, 1.6, 2.4, 3.0}, std::vector<double>(6, 8.0)};
  cruise.with_speed = false;
  const Estimates& e = cruise.run(30);
  // No speed stream: the operating state is the fallback's (a constant rotation in the
  // groove spectrum is a steady cruise), and says so.
  EXPECT_EQ(e.state_source, StateSource::kFallback);
  EXPECT_EQ(e.operating_state, alarm::OperatingState::kSteady);
  EXPECT_FALSE(e.degraded.empty());
  ASSERT_TRUE(e.spectrum_rotation_hz);
  // The spectrum's interpolated peak of a noise-free signal: 0.2 %.
  EXPECT_NEAR(*e.spectrum_rotation_hz / (7.0 / (2 * kPi * 2.8)), 1.0, 0.002);
  EXPECT_EQ(e.modal.rotation_source, estimate::RotationSource::kSpectrum);
}

// A value outside the kind's physical range breaks the run: it never reaches an estimator.
TEST(EstimatorSet, OutOfRangeSamplesNeverReachTheEstimators) {
  const config::MonitorConfig config = testing::paper_monitor_config();
  Cruise cruise{config, 9.47, {0.3, 1.5, 2.5, 4.53}, {6.44, 6.44, 6.44, 6.44}};
  cruise.run(20);
  // One absurd pressure (1e6 MPa, beyond the 40 MPa range) on cylinder 2.
  cruise.push({ingest::ChannelKind::kEqualizerPressure, 2}, kT0 + 20, 0.02, {6.44, 1e6, 6.44});
  const Estimates& e = cruise.set.refresh(kT0 + 20.1, cruise.ingestor);
  for (double t : e.tension.tension_n) EXPECT_LT(t, 200e3);
}

}  // namespace
}  // namespace catenary::service
