// The slow-drift scenario (config/scenarios/slow-drift.json) through the real pipeline and its
// history as wired: the history_drift_log fixture ran catenary-synth, then `catenaryd --replay
// LOG --history FILE`, which records the trips the pipeline itself publishes (event/trip from
// its TripDetector), publishes estimate/forecast after each and evaluates the forecast/rope-<k>
// warnings in its own alarm engine. The history records 14 trips, rope 3's b falls about 0.015
// per trip, the forecast's trips to resonance shrink trip by trip, and its warning comes before
// the collision alarm. The history written (drift/history.db) is what the browser test's
// report reads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "catenary/history/forecast.h"
#include "catenary/history/store.h"
#include "catenary/wire/forecast_payload.h"
#include "catenary/wire/recorded_log.h"

namespace catenary::history {
namespace {

using nlohmann::json;

const std::string kDir = HISTORY_DRIFT_DIR;
const std::string kPrefix = "catenary/yaoqiao/main/";
constexpr int kTrips = 14;                // the scenario's
constexpr double kDriftPerTrip = -0.015;  // rope 3's share per trip, before the pipeline's estimate

struct DriftRun {
  std::vector<std::optional<double>> trips_to_resonance;  // rope 3, from each estimate/forecast
  std::vector<double> forecast_t;
  std::optional<double> forecast_warning_t;               // forecast/rope-3 raised
  std::optional<double> collision_t;                      // the first collision alarm raised
  std::size_t pipeline_trips = 0;                         // event/trip messages
  double first_t = 0;
  std::vector<TripRecord> trips;
  std::string error;
};

const DriftRun& run() {
  static const DriftRun r = [] {
    DriftRun out;
    const std::string replay = kDir + "/replay.jsonl", db = kDir + "/history.db";
    if (!std::filesystem::exists(replay) || !std::filesystem::exists(db)) {
      out.error = "the history_drift_log fixture did not run (no " + replay + " or " + db + ")";
      return out;
    }
    std::ifstream in(replay);
    wire::LogReader reader(in);
    bool first = true;
    for (;;) {
      const wire::LogLine line = reader.next();
      if (line.kind == wire::LogLine::Kind::kEnd) break;
      if (line.kind != wire::LogLine::Kind::kRecord) continue;
      if (first) out.first_t = line.record.receive_time_s, first = false;
      const std::string topic = line.record.topic.substr(kPrefix.size());
      if (topic == "event/trip") ++out.pipeline_trips;
      if (topic == "event/alarm") {
        const json j = json::parse(line.record.payload);
        if (j["to"] != "unack_active") continue;
        if (j["type"] == "collision" && !out.collision_t) out.collision_t = j["t"].get<double>();
        if (j["type"] == "forecast" && j["subject"] == "rope-3" && !out.forecast_warning_t)
          out.forecast_warning_t = j["t"].get<double>();
      }
      if (topic == wire::kForecastPath) {
        std::string why;
        const auto f = wire::decode_forecast(line.record.payload, &why);
        if (!f) {
          out.error = "estimate/forecast: " + why;
          return out;
        }
        out.forecast_t.push_back(f->t_s);
        for (const auto& rope : f->ropes)
          if (rope.rope == 3) out.trips_to_resonance.push_back(rope.trips_to_resonance);
      }
    }
    auto store = Store::open(db, OpenMode::kReadOnly, &out.error);
    if (!store) return out;
    out.trips = store->trips();
    return out;
  }();
  return r;
}

TEST(DriftScenario, EveryTripThePipelineFoundIsRecordedWithEveryRope) {
  const DriftRun& r = run();
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.pipeline_trips, static_cast<size_t>(kTrips));
  ASSERT_EQ(r.trips.size(), static_cast<size_t>(kTrips));
  for (const TripRecord& t : r.trips) {
    ASSERT_EQ(t.ropes.size(), 4u) << "trip " << t.id;
    // A standard trip of the hoist file: 670 m at 9.47 m/s. The trip detector integrates the
    // 20 Hz speed stream over the trip's samples: within 1 % of the distance, and the cruise
    // speed within 1 % of the profile's.
    ASSERT_TRUE(t.trip.distance_m && t.trip.cruise_speed_m_per_s) << "trip " << t.id;
    EXPECT_NEAR(*t.trip.distance_m, 670, 6.7);
    EXPECT_NEAR(*t.trip.cruise_speed_m_per_s, 9.47, 0.095);
    for (const RopeRecord& p : t.ropes) {
      EXPECT_TRUE(p.b_mean && p.f1_hz && p.tension_mean_n) << "trip " << t.id << " rope " << p.rope;
      EXPECT_TRUE(p.measured_max_mm) << "the scenario has transverse streams (trip " << t.id << ")";
    }
    // P_A at cruise, empty: 129.5 kN by the paper's Eq. 3 (docs/model.md); the estimate is
    // from pressures with 0.02 MPa noise over 0.0201 m2 (about 400 N per sample).
    ASSERT_TRUE(t.mean_tension_n);
    EXPECT_NEAR(*t.mean_tension_n, 129500, 1500);
    EXPECT_EQ(t.wheels.size(), 5u);
  }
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

TEST(DriftScenario, TheCommissioningBaselineIsTheFirstTrips) {
  const DriftRun& r = run();
  ASSERT_TRUE(r.error.empty()) << r.error;
  std::string error;
  auto store = Store::open(kDir + "/history.db", OpenMode::kReadOnly, &error);
  ASSERT_TRUE(store) << error;
  // config/catenaryd.json leaves history.baseline_trips at its default, 3.
  const auto marks = store->baseline();
  ASSERT_EQ(marks.size(), 3u);
  for (std::size_t i = 0; i < marks.size(); ++i) EXPECT_EQ(marks[i].trip_id, r.trips[i].id);
}

TEST(DriftScenario, TripsToResonanceShrinkTripByTripAndTheWarningComesBeforeTheCollision) {
  const DriftRun& r = run();
  ASSERT_TRUE(r.error.empty()) << r.error;
  // One forecast after each trip, published with the trip's end.
  ASSERT_EQ(r.trips_to_resonance.size(), static_cast<size_t>(kTrips));
  // From the first forecast (forecast_min_trips = 4) until resonance is reached, every trip
  // brings it nearer.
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
    std::printf("forecast warning at %.1f s, collision at %.1f s\n", *r.forecast_warning_t - r.first_t,
                *r.collision_t - r.first_t);
  ASSERT_TRUE(r.collision_t) << "the pipeline raised no collision alarm on this scenario";
  ASSERT_TRUE(r.forecast_warning_t) << "no forecast/rope-3 warning from the pipeline's alarm engine";
  EXPECT_LT(*r.forecast_warning_t, *r.collision_t);
  // Long enough before it to act: at least two trips (about 100 s each) earlier.
  EXPECT_GT(*r.collision_t - *r.forecast_warning_t, 200);
}

}  // namespace
}  // namespace catenary::history
