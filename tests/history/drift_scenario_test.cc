// The slow-drift scenario (config/scenarios/slow-drift.json) through the real pipeline: the
// history_drift_log fixture ran catenary-synth and catenaryd --replay; the trips are the
// pipeline's own event/trip messages (its TripDetector on the speed stream). The history records 14 trips, rope 3's b falls about 0.015 per trip, the forecast's
// trips to resonance shrink trip by trip, and its warning comes before the collision alarm.
// The history written here (drift/history.db) is what the browser test's report reads.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/history/history.h"
#include "pipeline_stream.h"

namespace catenary::history {
namespace {

using nlohmann::json;

const std::string kDir = HISTORY_DRIFT_DIR;
const std::string kPrefix = "catenary/yaoqiao/main";
constexpr int kTrips = 14;          // the scenario's
constexpr double kDriftPerTrip = -0.015;  // rope 3's share per trip, before the pipeline's estimate
constexpr double kWarnTrips = 4;    // the forecast warning's threshold in this test

struct DriftRun {
  std::vector<testing::TimedMessage> stream;
  std::vector<std::optional<double>> trips_to_resonance;  // rope 3, after each trip
  std::vector<double> trip_end_t;
  std::optional<double> forecast_warning_t;               // forecast/rope-3 raised
  std::optional<double> collision_t;                      // the first collision alarm raised
  std::vector<TripRecord> trips;
  std::string error;
};

const DriftRun& run() {
  static const DriftRun r = [] {
    DriftRun out;
    const std::string replay = kDir + "/replay.jsonl", log = kDir + "/drift.log";
    if (!std::filesystem::exists(replay) || !std::filesystem::exists(log)) {
      out.error = "the history_drift_log fixture did not run (no " + replay + ")";
      return out;
    }
    out.stream = testing::read_replay_output(replay, kPrefix);
    // ctest runs each test of this file in its own process, two at a time: each writes its
    // own database.
    const std::string db = kDir + "/history-" + std::to_string(::getpid()) + ".db";
    std::filesystem::remove(db);
    std::filesystem::remove(db + "-wal");
    std::filesystem::remove(db + "-shm");
    HistoryOptions o;
    o.file = db;
    o.hoist = {7.86, 43.74, 2.25, 10, 0.1};  // config/hoists/yaoqiao.json; the daemon's resonance_min_excitation_mm
    o.baseline_trips = 3;
    o.forecast_warn_trips = kWarnTrips;
    auto h = History::open(o, &out.error);
    if (!h) return out;
    // The forecast alarms as the daemon will evaluate them: one rule per rope, the value once
    // per trip at its end.
    std::vector<alarm::AlarmRule> rules;
    for (int k = 1; k <= 4; ++k) rules.push_back(forecast_rule(k, kWarnTrips));
    alarm::AlarmEngine engine(rules);
    for (const auto& tm : out.stream) {
      const wire::OutMessage& m = tm.message;
      if (m.kind == wire::Kind::kAlarmEvent && !out.collision_t) {
        const json j = json::parse(m.payload);
        if (j["type"] == "collision" && j["to"] == "unack_active") out.collision_t = j["t"].get<double>();
      }
      for (const wire::OutMessage& p : h->on_output(m)) {
        if (p.path != "estimate/forecast") continue;
        const json f = json::parse(p.payload);
        out.trip_end_t.push_back(f["t"].get<double>());
        for (const RopeForecast& rf : h->forecast()->ropes) {
          if (rf.rope == 3) out.trips_to_resonance.push_back(rf.resonance ? std::optional<double>(rf.resonance->trips) : std::nullopt);
          for (const auto& t : engine.update(alarm::forecast_id(rf.rope), forecast_alarm_value(rf), f["t"].get<double>(),
                                             {alarm::OperatingState::kStopped}, forecast_alarm_detail(rf)))
            if (rf.rope == 3 && t.to == alarm::IsaState::kUnackActive && !out.forecast_warning_t) out.forecast_warning_t = t.t_s;
        }
      }
    }
    if (h->counters().write_failures) out.error = h->last_error();
    out.trips = h->store().trips();
    return out;
  }();
  return r;
}

TEST(DriftScenario, EveryTripIsRecordedWithEveryRope) {
  const DriftRun& r = run();
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.trips.size(), static_cast<size_t>(kTrips));
  for (const TripRecord& t : r.trips) {
    ASSERT_EQ(t.ropes.size(), 4u) << "trip " << t.id;
    // A standard trip of the hoist file: 670 m at 9.47 m/s (the finder integrates the
    // 20 Hz speed stream: within a metre).
    EXPECT_NEAR(*t.trip.distance_m, 670, 1.0);
    EXPECT_NEAR(*t.trip.cruise_speed_m_per_s, 9.47, 0.01);
    for (const RopeRecord& p : t.ropes) {
      EXPECT_TRUE(p.b_mean && p.f1_hz && p.tension_mean_n) << "trip " << t.id << " rope " << p.rope;
      EXPECT_TRUE(p.measured_max_mm) << "the scenario has transverse streams";
    }
    // P_A at cruise, empty: 129.5 kN by the paper's Eq. 3 (docs/model.md); the estimate is
    // from pressures with 0.02 MPa noise over 0.0201 m2 (about 400 N per sample).
    EXPECT_NEAR(*t.mean_tension_n, 129500, 1500);
    EXPECT_EQ(t.wheels.size(), 5u);
  }
  // The commissioning baseline: the first three.
  EXPECT_EQ(r.trips[2].id, 3);
}

TEST(DriftScenario, RopeThreesShareFallsAsTheScenarioDrivesIt) {
  const DriftRun& r = run();
  ASSERT_EQ(r.trips.size(), static_cast<size_t>(kTrips)) << r.error;
  // The scenario sets b_3 = 1 - 0.015 i (the other three take it up, sum 4); the estimate
  // (a 90 s window that spans the rest before a trip) lags a little: the fitted slope over
  // the trips must be the scenario's within 15 %.
  std::vector<double> x, y;
  for (const TripRecord& t : r.trips) x.push_back(static_cast<double>(t.id)), y.push_back(*t.ropes[2].b_mean);
  const LineFit f = fit_line(x, y);
  EXPECT_NEAR(f.slope, kDriftPerTrip, 0.15 * std::abs(kDriftPerTrip));
  // f1 falls with it: f ~ sqrt(b) at c << sqrt(P/rho), so f1 of the last trip against the
  // first is about sqrt(b_last / b_first) (within 1 %).
  const RopeRecord& first = r.trips.front().ropes[2];
  const RopeRecord& last = r.trips.back().ropes[2];
  EXPECT_NEAR(*last.f1_hz / *first.f1_hz, std::sqrt(*last.b_mean / *first.b_mean), 0.01);
}

TEST(DriftScenario, TripsToResonanceShrinkTripByTripAndTheWarningComesBeforeTheCollision) {
  const DriftRun& r = run();
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.trips_to_resonance.size(), static_cast<size_t>(kTrips));
  // From the first forecast (min_trips = 4) until resonance is reached, every trip brings it
  // nearer.
  size_t first = 0;
  while (first < r.trips_to_resonance.size() && !r.trips_to_resonance[first]) ++first;
  ASSERT_EQ(first, 3u) << "the first forecast comes with the 4th trip";
  size_t shrinking = 0;
  // Until the resonance is less than a trip ahead: then the next trip passes it, and the
  // forecast looks for the next resonance further on.
  for (size_t i = first + 1; i < r.trips_to_resonance.size() && r.trips_to_resonance[i] && *r.trips_to_resonance[i - 1] > 1;
       ++i) {
    EXPECT_LT(*r.trips_to_resonance[i], *r.trips_to_resonance[i - 1]) << "after trip " << i + 1;
    ++shrinking;
  }
  EXPECT_GE(shrinking, 5u);
  for (size_t i = 0; i < r.trips_to_resonance.size(); ++i)
    std::printf("trip %zu: trips to resonance %s\n", i + 1,
                r.trips_to_resonance[i] ? std::to_string(*r.trips_to_resonance[i]).c_str() : "null");
  if (r.forecast_warning_t && r.collision_t)
    std::printf("forecast warning at %.1f s, collision at %.1f s\n", *r.forecast_warning_t - r.stream.front().t_s,
                *r.collision_t - r.stream.front().t_s);
  ASSERT_TRUE(r.collision_t) << "the pipeline raised no collision alarm on this scenario";
  ASSERT_TRUE(r.forecast_warning_t) << "no forecast warning";
  EXPECT_LT(*r.forecast_warning_t, *r.collision_t);
  // Long enough before it to act: at least two trips (about 100 s each) earlier.
  EXPECT_GT(*r.collision_t - *r.forecast_warning_t, 200);
}

}  // namespace
}  // namespace catenary::history
