// The baseline: fingerprint means, the comparison, and the command with its replies.
#include "catenary/history/baseline.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "catenary/history/store.h"
#include "history_test_support.h"
#include "mosquitto_broker.h"

namespace catenary::history {
namespace {

using nlohmann::json;
using testing::make_trip;

TEST(Baseline, TheFingerprintIsTheMeanOfItsTripsAndTripsAreComparedPerRope) {
  std::vector<TripRecord> trips;
  for (int i = 0; i < 3; ++i) trips.push_back(make_trip(i, 5, 3)), trips.back().id = i + 1;
  trips[1].ropes[0].f1_hz.reset();  // a missing figure is left out of its mean
  const Fingerprint f = fingerprint(trips);
  EXPECT_EQ(f.trips, (std::vector<std::int64_t>{1, 2, 3}));
  ASSERT_EQ(f.ropes.size(), 5u);
  // Rope 3: b = 1 - 0.01 i over i = 0..2 -> 0.99.
  EXPECT_NEAR(*f.ropes.at(3).b_mean, 0.99, 1e-12);
  EXPECT_NEAR(*f.ropes.at(1).f1_hz, 1.4, 1e-12);
  EXPECT_NEAR(f.harmonics.at({"sheave-2", 2}), 1.01, 1e-12);

  TripRecord later = make_trip(10, 5, 3);
  later.id = 11;
  later.ropes[4].f1_hz.reset();
  const Comparison c = compare(later, f);
  ASSERT_EQ(c.ropes.size(), 5u);
  EXPECT_NEAR(*c.ropes[2].b, (1 - 0.10) - 0.99, 1e-12);
  EXPECT_NEAR(*c.ropes[2].tension_pct, 100 * ((0.90 / 0.99) - 1), 1e-9);
  EXPECT_NEAR(*c.ropes[2].predicted_max_mm, 30 - 21, 1e-12);
  EXPECT_FALSE(c.ropes[4].f1_hz);  // missing on the trip: no difference, not -1.4
  bool found = false;
  for (const auto& h : c.harmonics)
    if (h.wheel == "sheave-1" && h.order == 2) {
      found = true;
      EXPECT_NEAR(h.amplitude_mm, 1.10 - 1.01, 1e-12);
    }
  EXPECT_TRUE(found);
}

TEST(Baseline, TheCommandMarksTheStoredTripsOfItsRange) {
  test::TempDir dir("history-baseline");
  std::string error;
  auto s = Store::open(dir.file("h.db"), OpenMode::kReadWrite, &error);
  ASSERT_TRUE(s) << error;
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(s->add_trip(make_trip(i)));
  const json ok = json::parse(baseline_command(*s, R"({"from_trip": 2, "to_trip": 4, "by": "J. Engineer"})", 1765660000.5));
  EXPECT_EQ(ok["ok"], true);
  EXPECT_EQ(ok["command"], "history/baseline");
  EXPECT_EQ(ok["trips"], json({2, 3, 4}));
  EXPECT_EQ(ok["by"], "J. Engineer");
  EXPECT_EQ(ok["t"], 1765660000.5);
  const auto marks = s->baseline();
  ASSERT_EQ(marks.size(), 3u);
  EXPECT_EQ(marks[0].trip_id, 2);
  EXPECT_EQ(marks[0].by, "J. Engineer");
  EXPECT_EQ(marks[0].source, "command");
  // A second command replaces the first; to_trip defaults to from_trip.
  EXPECT_EQ(json::parse(baseline_command(*s, R"({"from_trip": 5})", 1))["trips"], json({5}));
  ASSERT_EQ(s->baseline().size(), 1u);
  EXPECT_EQ(s->baseline()[0].by, "operator");

  auto reason = [&](const std::string& payload) {
    const json r = json::parse(baseline_command(*s, payload, 1));
    EXPECT_EQ(r["ok"], false) << payload;
    return r.value("reason", std::string());
  };
  EXPECT_EQ(reason("[1, 2]"), "payload is not a JSON object");
  EXPECT_EQ(reason(R"({"to_trip": 3})"), "\"from_trip\" must be a trip id (an integer >= 1)");
  EXPECT_EQ(reason(R"({"from_trip": "2"})"), "\"from_trip\" must be a trip id (an integer >= 1)");
  EXPECT_EQ(reason(R"({"from_trip": 4, "to_trip": 2})"), "\"to_trip\" is before \"from_trip\"");
  EXPECT_EQ(reason(R"({"from_trip": 1, "until": 2})"), "unknown key \"until\" (known: from_trip, to_trip, by)");
  EXPECT_EQ(reason(R"({"from_trip": 1, "by": ""})"), "\"by\" must be a short string (1..64 bytes)");
  EXPECT_EQ(reason(R"({"from_trip": 50, "to_trip": 60})"), dir.file("h.db") + ": no stored trip with an id in 50..60");
  // A refused command leaves the baseline as it was.
  ASSERT_EQ(s->baseline().size(), 1u);
  EXPECT_EQ(s->baseline()[0].trip_id, 5);
}

}  // namespace
}  // namespace catenary::history
