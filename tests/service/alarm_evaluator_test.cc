#include "catenary/service/alarm_evaluator.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "hoist_configs.h"

namespace catenary::service {
namespace {

constexpr double kT0 = 1765650000.0;

// Estimates built by hand: a steady cruise, every channel healthy, the given b per rope.
Estimates steady_estimates(const config::MonitorConfig& c, const std::vector<double>& b) {
  Estimates e;
  e.t_s = kT0;
  e.rotation.valid = true;
  e.rotation.t_s = kT0;
  e.rotation.state = estimate::OperatingState::kSteady;
  e.rotation.speed_m_per_s = c.hoist.standard_trip.cruise_speed_m_per_s;
  e.operating_state = alarm::OperatingState::kSteady;
  const size_t n = size_t(c.hoist.rope_count());
  e.sheaves.resize(n);
  e.measured_transverse_mm.assign(n, 0);
  e.transverse_current.assign(n, false);
  e.transverse_last_t_s.assign(n, std::nullopt);
  e.tension.valid = true;
  e.tension.imbalance = b;
  e.tension.imbalance_min = b;
  e.tension.imbalance_max = b;
  e.tension.tension_n.assign(n, 130e3);
  e.pressures_ok = true;
  return e;
}

struct Evaluation {
  const config::MonitorConfig& config;
  alarm::AlarmEngine engine{config.rules};
  AlarmEvaluator evaluator{config, engine};
  std::vector<alarm::AlarmTransition> transitions = {};
  void run(const Estimates& e, const PredictionStatus& p, double now_s, double start_s) {
    evaluator.evaluate(e, p, now_s, start_s, [&](std::vector<alarm::AlarmTransition>&& t) {
      transitions.insert(transitions.end(), t.begin(), t.end());
    });
  }
  std::optional<double> value(const alarm::AlarmId& id) const { return engine.state(id).value; }
};

TEST(AlarmEvaluator, ImbalanceIsTheShareEachRopeDepartsFromTheMean) {
  for (const config::MonitorConfig& c : {testing::paper_monitor_config(), testing::second_hoist_monitor_config()}) {
    Evaluation ev{c};
    std::vector<double> b(size_t(c.hoist.rope_count()), 1.0);
    b.front() = 1.06;
    b.back() = 0.88;
    ev.run(steady_estimates(c, b), {}, kT0, kT0 - 100);
    for (int k = 1; k <= c.hoist.rope_count(); ++k)
      EXPECT_NEAR(*ev.value(alarm::imbalance_id(k)), 100 * std::abs(b[size_t(k - 1)] - 1), 1e-9) << "rope " << k;
  }
}

TEST(AlarmEvaluator, CollisionIsTheSumOfTwoPredictedAmplitudesAgainstTheClearSpacing) {
  const config::MonitorConfig c = testing::second_hoist_monitor_config();
  Evaluation ev{c};
  PredictionResult p;
  p.ok = true;
  p.t_s = kT0;
  for (int k = 1; k <= 6; ++k) {
    CatenaryPrediction cp;
    cp.catenary = k;
    cp.ok = true;
    cp.max_amplitude_m = 0.010 * k;  // 10, 20, ... 60 mm
    p.catenaries.push_back(cp);
  }
  ev.run(steady_estimates(c, std::vector<double>(6, 1.0)), {&p, kT0 - 1}, kT0, kT0 - 100);
  const double spacing_mm = c.hoist.clear_spacing_m * 1e3;  // 300 mm
  for (int k = 1; k < 6; ++k)
    EXPECT_NEAR(*ev.value(alarm::collision_id(k)), 100 * (10.0 * k + 10.0 * (k + 1)) / spacing_mm, 1e-9);
  for (int k = 1; k <= 6; ++k) EXPECT_NEAR(*ev.value(alarm::amplitude_id(k)), 10.0 * k, 1e-9);
  EXPECT_EQ(*ev.value(alarm::model_id()), 0.0);
}

// One alarm, one current value: a catenary's measured transverse motion larger than its
// prediction is the amplitude its amplitude alarm shows and the one both of its collision
// sums use (before, the table showed 496 mm measured while the collision used 224 mm).
TEST(AlarmEvaluator, AMeasuredAmplitudeIsTheSameInItsAmplitudeAndCollisionAlarms) {
  for (const config::MonitorConfig& c : {testing::paper_monitor_config(), testing::second_hoist_monitor_config()}) {
    const int n = c.hoist.rope_count();
    Evaluation ev{c};
    PredictionResult p;
    p.ok = true;
    p.t_s = kT0;
    for (int k = 1; k <= n; ++k) {
      CatenaryPrediction cp;
      cp.catenary = k;
      cp.ok = true;
      cp.max_amplitude_m = 0.020;  // 20 mm each
      p.catenaries.push_back(cp);
    }
    Estimates e = steady_estimates(c, std::vector<double>(size_t(n), 1.0));
    const int loud = n - 1;  // a catenary with two neighbours (n >= 3)
    e.transverse_current[size_t(loud - 1)] = true;
    e.measured_transverse_mm[size_t(loud - 1)] = 75;  // larger than the prediction: it counts
    e.transverse_current[size_t(n - 1)] = true;
    e.measured_transverse_mm[size_t(n - 1)] = 5;      // smaller: the prediction counts
    ev.run(e, {&p, kT0 - 1}, kT0, kT0 - 100);
    const double spacing_mm = c.hoist.clear_spacing_m * 1e3;
    auto amp = [&](int k) { return *ev.value(alarm::amplitude_id(k)); };
    EXPECT_NEAR(amp(loud), 75, 1e-9);
    EXPECT_NEAR(amp(n), 20, 1e-9);
    EXPECT_NEAR(amp(1), 20, 1e-9);
    for (int k = 1; k < n; ++k)
      EXPECT_NEAR(*ev.value(alarm::collision_id(k)), 100 * (amp(k) + amp(k + 1)) / spacing_mm, 1e-9) << k;
    EXPECT_NE(ev.engine.state(alarm::amplitude_id(loud)).message.find("measured 75 mm"), std::string::npos)
        << ev.engine.state(alarm::amplitude_id(loud)).message;
    EXPECT_NE(ev.engine.state(alarm::collision_id(loud)).message.find("measured 75"), std::string::npos)
        << ev.engine.state(alarm::collision_id(loud)).message;
  }
}

TEST(AlarmEvaluator, ResonanceIsTheSmallestMarginToAPresentHarmonic) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  Evaluation ev{c};
  Estimates e = steady_estimates(c, std::vector<double>(4, 1.0));
  e.modal.valid = true;
  for (int k = 1; k <= 4; ++k) {
    estimate::CatenaryModalState cat;
    cat.catenary = k;
    // Mode 1 at 2 % from harmonic 2, present (4 mm); mode 2 at 0.5 % from harmonic 4, absent
    // (below resonance_min_excitation_mm): the margin is 2 %.
    estimate::ModeMatch m1;
    m1.pair = {1, 1.3668, 2, 1.34, 0.02};
    m1.sheave_amplitude_mm = 4.0;
    estimate::ModeMatch m2;
    m2.pair = {2, 2.6934, 4, 2.68, 0.005};
    m2.sheave_amplitude_mm = 0.01;
    cat.modes = {m1, m2};
    e.modal.catenaries.push_back(cat);
  }
  ev.run(e, {}, kT0, kT0 - 100);
  for (int k = 1; k <= 4; ++k) EXPECT_NEAR(*ev.value(alarm::resonance_id(k)), 2.0, 1e-9);
}

// A required stream never received raises its sensor alarm only after the start-up grace; an
// optional one never; and a groove whose channel is unhealthy is not evaluated.
TEST(AlarmEvaluator, SensorsAfterTheGraceAndNoDeflectionFromAFaultySensor) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  Evaluation ev{c};
  Estimates e = steady_estimates(c, std::vector<double>(4, 1.0));
  ingest::ChannelHealth speed;
  speed.channel = {ingest::ChannelKind::kWinderSpeed, 0};
  speed.name = "winder-speed";
  speed.problems.push_back({ingest::HealthProblemKind::kNeverReceived, "winder-speed: never received"});
  ingest::ChannelHealth position = speed;
  position.channel = {ingest::ChannelKind::kWinderPosition, 0};
  position.name = "winder-position";
  ingest::ChannelHealth sheave4;
  sheave4.channel = {ingest::ChannelKind::kSheaveDeflection, 4};
  sheave4.name = "sheave-4-deflection";
  sheave4.problems.push_back({ingest::HealthProblemKind::kStuck, "sheave-4-deflection: stuck"});
  e.health = {speed, position, sheave4};
  e.sheaves[3].deflection.valid = true;
  e.sheaves[3].deflection.amplitude_mm = 9;
  const double grace = c.estimation.startup_grace_s;
  ev.run(e, {}, kT0, kT0 - grace / 2);
  EXPECT_FALSE(ev.value(alarm::sensor_id("winder-speed")));  // within the grace: not evaluated
  ev.run(e, {}, kT0 + grace, kT0 - grace / 2);
  EXPECT_EQ(*ev.value(alarm::sensor_id("winder-speed")), 1.0);
  EXPECT_EQ(*ev.value(alarm::sensor_id("winder-position")), 0.0);
  EXPECT_EQ(*ev.value(alarm::sensor_id("sheave-4-deflection")), 1.0);
  EXPECT_FALSE(ev.value(alarm::sheave_deflection_id(4)));
}

// A worn groove stays worn while the wheels stand: its deflection alarm keeps its state
// through a stop (held, marked so, no transition) and only the next observation clears it.
// An alarm type that does not persist unobserved, configured to mean something only while
// steady, is still suppressed at the stop.
TEST(AlarmEvaluator, DeflectionIsHeldThroughAStopAndClearedOnlyByAnObservation) {
  config::MonitorConfig c = testing::paper_monitor_config();
  for (auto& r : c.rules)
    if (r.id.type == alarm::AlarmType::kImbalance) r.meaningful_in = {alarm::OperatingState::kSteady};
  Evaluation ev{c};
  const alarm::AlarmId worn = alarm::sheave_deflection_id(4);
  Estimates e = steady_estimates(c, {1.2, 0.95, 0.93, 0.92});  // rope 1 at 20 %: active
  e.state_source = StateSource::kSpeed;
  e.sheaves[3].deflection.valid = true;
  e.sheaves[3].deflection.amplitude_mm = 3.0;  // over the 2 mm limit; on-delay 10 s
  for (int i = 0; i <= 12; ++i) ev.run(e, {}, kT0 + i, kT0 - 100);
  ASSERT_TRUE(ev.engine.state(worn).active);
  ASSERT_TRUE(ev.engine.state(alarm::imbalance_id(1)).active);
  const double since = *ev.engine.state(worn).since_s;
  EXPECT_FALSE(ev.evaluator.marks(worn).held);
  EXPECT_TRUE(ev.evaluator.marks(worn).degraded.empty());
  ev.evaluator.take_marks_changed();

  // The stop: no deflection can be measured (the estimate is not valid either).
  ev.transitions.clear();
  e.operating_state = alarm::OperatingState::kStopped;
  e.rotation.state = estimate::OperatingState::kStopped;
  e.sheaves[3].deflection.valid = false;
  for (int i = 13; i <= 120; ++i) ev.run(e, {}, kT0 + i, kT0 - 100);
  for (const auto& t : ev.transitions) EXPECT_NE(t.id, worn) << "held, yet " << alarm::isa_state_name(t.to);
  EXPECT_TRUE(ev.engine.state(worn).active);
  EXPECT_EQ(*ev.engine.state(worn).since_s, since);
  EXPECT_TRUE(ev.evaluator.marks(worn).held);
  EXPECT_EQ(ev.evaluator.marks(worn).held_since_s.value_or(0), kT0 + 13);
  EXPECT_NE(ev.evaluator.marks(worn).held_reason.find("stopped"), std::string::npos);
  const auto changed = ev.evaluator.take_marks_changed();
  EXPECT_NE(std::find(changed.begin(), changed.end(), worn), changed.end());
  // Suppressed by design: the imbalance rule here means something only while steady.
  EXPECT_TRUE(ev.engine.state(alarm::imbalance_id(1)).suppressed);
  EXPECT_FALSE(ev.evaluator.marks(alarm::imbalance_id(1)).held);

  // The next trip observes a repaired groove: released at once, cleared after the off-delay.
  ev.transitions.clear();
  e.operating_state = alarm::OperatingState::kSteady;
  e.rotation.state = estimate::OperatingState::kSteady;
  e.sheaves[3].deflection.valid = true;
  e.sheaves[3].deflection.amplitude_mm = 1.0;
  ev.run(e, {}, kT0 + 121, kT0 - 100);
  EXPECT_FALSE(ev.evaluator.marks(worn).held);
  EXPECT_TRUE(ev.engine.state(worn).active);  // the off-delay (30 s) runs
  for (int i = 122; i <= 160; ++i) ev.run(e, {}, kT0 + i, kT0 - 100);
  EXPECT_FALSE(ev.engine.state(worn).active);
}

// Without a current speed stream every primary alarm is still evaluated, marked degraded;
// a sensor alarm is not a primary alarm and carries no mark.
TEST(AlarmEvaluator, PrimaryAlarmsFromTheFallbackStateAreMarkedDegraded) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  Evaluation ev{c};
  Estimates e = steady_estimates(c, {1.2, 0.95, 0.93, 0.92});
  e.state_source = StateSource::kFallback;
  e.degraded = "no current speed stream: the state comes from the groove spectrum";
  e.sheaves[3].deflection.valid = true;
  e.sheaves[3].deflection.amplitude_mm = 3.0;
  for (int i = 0; i <= 12; ++i) ev.run(e, {}, kT0 + i, kT0 - 100);
  EXPECT_TRUE(ev.engine.state(alarm::sheave_deflection_id(4)).active);
  EXPECT_TRUE(ev.engine.state(alarm::imbalance_id(1)).active);
  const std::string why = ev.evaluator.marks(alarm::sheave_deflection_id(4)).degraded;
  EXPECT_NE(why.find("no current speed stream"), std::string::npos) << why;
  EXPECT_EQ(ev.evaluator.marks(alarm::imbalance_id(1)).degraded, why);
  EXPECT_TRUE(ev.evaluator.marks(alarm::model_id()).degraded.empty());
}

}  // namespace
}  // namespace catenary::service
