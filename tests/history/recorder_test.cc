// The trip recorder on messages made by hand: what lies in the trip and its cruise is
// aggregated, what lies outside is not, missing streams give nulls, any rope count.
#include "catenary/history/trip_recorder.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace catenary::history {
namespace {

using nlohmann::json;
using wire::Kind;

constexpr double kT0 = 1765650000.0;

wire::OutMessage msg(Kind kind, const std::string& path, const json& payload) {
  return {kind, path, payload.dump(), std::nullopt};
}

json tension(double t, const std::vector<double>& b, double mean_n = 130000) {
  json ropes = json::array();
  for (size_t i = 0; i < b.size(); ++i)
    ropes.push_back({{"rope", i + 1}, {"tension_n", b[i] * mean_n}, {"imbalance", b[i]},
                     {"imbalance_min", b[i] - 0.01}, {"imbalance_max", b[i] + 0.01}});
  return {{"t", t}, {"valid", true}, {"mean_tension_n", mean_n}, {"ropes", ropes}};
}

json trip_event(double start, double end, double c0, double c1) {
  return {{"start_t", start}, {"end_t", end}, {"cruise_start_t", c0}, {"cruise_end_t", c1}, {"direction", "down"},
          {"load", "empty"}, {"cruise_speed_m_per_s", 9.47}, {"accel_m_per_s2", 0.75}, {"decel_m_per_s2", 0.75},
          {"distance_m", 670}, {"source", "speed"}, {"degraded", nullptr}};
}

TEST(TripRecorder, AggregatesWhatLiesInTheTripAndItsCruiseForSixRopes) {
  TripRecorder rec;
  const int ropes = 6;
  // Before the trip: must not count.
  rec.on_message(msg(Kind::kEstimate, "estimate/tension", tension(kT0 - 5, std::vector<double>(ropes, 2.0))));
  // During the trip (start kT0, cruise kT0+10..kT0+50, end kT0+60): b of rope k = 1 + 0.01 k
  // at t = kT0 + 5 (accelerating) and 1 + 0.03 k at kT0 + 30 (cruise).
  std::vector<double> b1, b2;
  for (int k = 1; k <= ropes; ++k) b1.push_back(1 + 0.01 * k), b2.push_back(1 + 0.03 * k);
  rec.on_message(msg(Kind::kEstimate, "estimate/tension", tension(kT0 + 5, b1, 120000)));
  rec.on_message(msg(Kind::kEstimate, "estimate/tension", tension(kT0 + 30, b2, 130000)));
  for (int k = 1; k <= ropes; ++k) {
    const std::string c = "catenary-" + std::to_string(k);
    for (double t : {kT0 + 5.0, kT0 + 20.0, kT0 + 40.0}) {
      const double f1 = t == kT0 + 5 ? 9.0 : 1.4 + 0.01 * k + (t - kT0) * 0.001;
      json modes = {{{"mode", 1}, {"f_hz", f1}, {"harmonic", 2}, {"excitation_hz", 1.34}, {"margin_pct", -3.0 - (t - kT0) / 10},
                     {"sheave_amplitude_mm", 1.0}, {"drum_amplitude_mm", nullptr}},
                    {{"mode", 2}, {"f_hz", 2 * f1}, {"harmonic", 4}, {"excitation_hz", 2.68}, {"margin_pct", 0.5},
                     {"sheave_amplitude_mm", 0.01}, {"drum_amplitude_mm", 0.02}}};  // not present: skipped
      rec.on_message(msg(Kind::kEstimate, "estimate/modal/" + c,
                         {{"t", t}, {"valid", true}, {"f_hz", {f1, 2 * f1}}, {"modes", modes}}));
    }
    rec.on_message(msg(Kind::kPrediction, "prediction/" + c, {{"t", kT0 + 15}, {"ok", true}, {"max_amplitude_mm", 10.0 * k}}));
    rec.on_message(msg(Kind::kPrediction, "prediction/" + c, {{"t", kT0 + 45}, {"ok", true}, {"max_amplitude_mm", 5.0 * k}}));
    // After the trip's end: not this trip's.
    rec.on_message(msg(Kind::kPrediction, "prediction/" + c, {{"t", kT0 + 70}, {"ok", true}, {"max_amplitude_mm", 999.0}}));
    for (double t : {kT0 + 20.0, kT0 + 40.0})
      rec.on_message(msg(Kind::kEstimate, "estimate/groove/sheave-" + std::to_string(k),
                         {{"t", t}, {"valid", true}, {"deflection_amplitude_mm", t == kT0 + 20 ? 1.0 : 2.0}, {"limit_mm", 2.0},
                          {"harmonics", {{{"n", 1}, {"amplitude_mm", 0.5}, {"phase_deg", t == kT0 + 20 ? 170.0 : -170.0}},
                                         {{"n", 2}, {"amplitude_mm", t == kT0 + 20 ? 1.0 : 3.0}, {"phase_deg", 10.0}}}}}));
  }
  rec.on_message(msg(Kind::kAlarmEvent, "event/alarm",
                     {{"id", 7}, {"t", kT0 + 33}, {"type", "imbalance"}, {"subject", "rope-6"}, {"from", "normal"},
                      {"to", "unack_active"}, {"cause", "condition"}, {"severity", "warning"}, {"value", 8.0},
                      {"limit", 7.5}, {"unit", "%"}, {"message", "b = 1.08"},
                      {"installation_id", "0123456789abcdef0123456789abcdef"}, {"run", 4}}));
  rec.on_message(msg(Kind::kAlarmEvent, "event/alarm",
                     {{"id", 6}, {"t", kT0 - 100}, {"type", "sensor"}, {"subject", "winder-speed"}, {"from", "normal"},
                      {"to", "unack_active"}, {"cause", "condition"}, {"severity", "alarm"}, {"value", 1},
                      {"limit", 1}, {"unit", ""}, {"message", "stale"}}));
  auto trip = rec.on_message(msg(Kind::kTrip, "event/trip", trip_event(kT0, kT0 + 60, kT0 + 10, kT0 + 50)));
  ASSERT_TRUE(trip);
  ASSERT_EQ(trip->ropes.size(), 6u);
  for (int k = 1; k <= ropes; ++k) {
    const RopeRecord& r = trip->ropes[static_cast<size_t>(k - 1)];
    EXPECT_EQ(r.rope, k);
    // b over the whole trip: the mean of the two; band extremes of both.
    EXPECT_NEAR(*r.b_mean, 1 + 0.02 * k, 1e-12);
    EXPECT_NEAR(*r.b_min, 1 + 0.01 * k - 0.01, 1e-12);
    EXPECT_NEAR(*r.b_max, 1 + 0.03 * k + 0.01, 1e-12);
    // Tension at cruise only.
    EXPECT_NEAR(*r.tension_mean_n, (1 + 0.03 * k) * 130000, 1e-6);
    // f1 at cruise: the mean of t = 20 and 40 s (the accelerating 9 Hz left out).
    EXPECT_NEAR(*r.f1_hz, 1.4 + 0.01 * k + 0.03, 1e-12);
    EXPECT_NEAR(*r.f2_hz, 2 * (1.4 + 0.01 * k + 0.03), 1e-12);
    // The smallest margin of a present harmonic at cruise: |-3 - 40/10| at t = 40... the
    // smallest |.| is at t = 20: 5 %; mode 2 (0.5 %) has no harmonic present.
    EXPECT_NEAR(*r.resonance_margin_pct, 5.0, 1e-12);
    EXPECT_NEAR(*r.predicted_max_mm, 10.0 * k, 1e-12);
    EXPECT_FALSE(r.measured_max_mm);
  }
  EXPECT_EQ(trip->mean_tension_n, 130000);
  ASSERT_EQ(trip->wheels.size(), 6u);  // no drum message
  EXPECT_EQ(trip->wheels[0].wheel, "sheave-1");
  EXPECT_NEAR(*trip->wheels[0].deflection_mm, 1.5, 1e-12);
  EXPECT_EQ(trip->wheels[5].wheel, "sheave-6");
  ASSERT_EQ(trip->harmonics.size(), 12u);
  EXPECT_EQ(trip->harmonics[1].order, 2);
  EXPECT_NEAR(trip->harmonics[1].amplitude_mm, 2.0, 1e-12);
  // Circular mean of +170 and -170 degrees: 180, not 0.
  EXPECT_NEAR(std::abs(*trip->harmonics[0].phase_deg), 180.0, 1e-9);
  ASSERT_EQ(trip->alarms.size(), 1u);
  EXPECT_EQ(trip->alarms[0].event_id, 7u);
  EXPECT_EQ(trip->alarms[0].installation_id, "0123456789abcdef0123456789abcdef");  // its identity
  EXPECT_EQ(trip->alarms[0].run, 4);
  EXPECT_TRUE(trip->alarms[0].raised());
  ASSERT_EQ(trip->alarms_before.size(), 1u);
  EXPECT_EQ(trip->alarms_before[0].subject, "winder-speed");
  EXPECT_EQ(trip->alarms_before[0].installation_id, "");  // no origin (a replay's): "" and 0
  EXPECT_EQ(trip->alarms_before[0].run, 0);
  EXPECT_FALSE(trip->clear_spacing_mm);

  // The next trip starts from nothing but what came after the first one's end (the 999 mm).
  auto next = rec.on_message(msg(Kind::kTrip, "event/trip", trip_event(kT0 + 65, kT0 + 120, kT0 + 75, kT0 + 110)));
  ASSERT_TRUE(next);
  ASSERT_EQ(next->ropes.size(), 6u);
  EXPECT_EQ(next->ropes[0].predicted_max_mm, 999.0);
  EXPECT_FALSE(next->ropes[0].b_mean);
  EXPECT_FALSE(next->ropes[0].f1_hz);
  EXPECT_TRUE(next->alarms.empty());
}

TEST(TripRecorder, MissingStreamsGiveNullsNotZeros) {
  TripRecorder rec;
  // Only tension, for two ropes; no modal, groove, prediction.
  rec.on_message(msg(Kind::kEstimate, "estimate/tension", tension(kT0 + 20, {1.1, 0.9})));
  auto trip = rec.on_message(msg(Kind::kTrip, "event/trip", trip_event(kT0, kT0 + 60, kT0 + 10, kT0 + 50)));
  ASSERT_TRUE(trip);
  ASSERT_EQ(trip->ropes.size(), 2u);
  EXPECT_NEAR(*trip->ropes[1].b_mean, 0.9, 1e-12);
  EXPECT_FALSE(trip->ropes[1].f1_hz);
  EXPECT_FALSE(trip->ropes[1].resonance_margin_pct);
  EXPECT_FALSE(trip->ropes[1].predicted_max_mm);
  EXPECT_TRUE(trip->wheels.empty());
  EXPECT_TRUE(trip->harmonics.empty());

  // An invalid tension estimate carries nothing; a trip without a cruise has no cruise figures.
  json invalid = tension(kT0 + 80, {1.5, 0.5});
  invalid["valid"] = false;
  rec.on_message(msg(Kind::kEstimate, "estimate/tension", invalid));
  rec.on_message(msg(Kind::kEstimate, "estimate/tension", tension(kT0 + 90, {1.2, 0.8})));
  json no_cruise = trip_event(kT0 + 70, kT0 + 100, 0, 0);
  no_cruise["cruise_start_t"] = nullptr;
  no_cruise["cruise_end_t"] = nullptr;
  auto second = rec.on_message(msg(Kind::kTrip, "event/trip", no_cruise));
  ASSERT_TRUE(second);
  EXPECT_NEAR(*second->ropes[0].b_mean, 1.2, 1e-12);
  EXPECT_FALSE(second->ropes[0].tension_mean_n);
  EXPECT_FALSE(second->mean_tension_n);
}

TEST(TripRecorder, BadPayloadsAreCountedWithTheirReasonAndOtherKindsIgnored) {
  TripRecorder rec;
  EXPECT_FALSE(rec.on_message({Kind::kTrip, "event/trip", "{\"start_t\": 5}", std::nullopt}));
  EXPECT_EQ(rec.counters().bad, 1u);
  EXPECT_EQ(rec.last_problem(), "event/trip: \"start_t\" and \"end_t\" must be numbers (epoch s)");
  EXPECT_FALSE(rec.on_message({Kind::kTrip, "event/trip", trip_event(10, 5, 6, 7).dump(), std::nullopt}));
  EXPECT_EQ(rec.last_problem(), "event/trip: \"end_t\" is before \"start_t\"");
  rec.on_message({Kind::kEstimate, "estimate/tension", "not json", std::nullopt});
  EXPECT_EQ(rec.last_problem(), "estimate/tension: not a JSON object");
  rec.on_message({Kind::kStatus, "status", "{}", std::nullopt});
  rec.on_message({Kind::kEstimate, "estimate/health", "{}", std::nullopt});
  EXPECT_EQ(rec.counters().ignored, 2u);
  EXPECT_EQ(rec.counters().bad, 3u);
}

}  // namespace
}  // namespace catenary::history
