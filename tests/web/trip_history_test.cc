// The History view's reader: a trip history file read read-only, every trip with its ropes,
// grooves and difference to the baseline, the forecast; without a file, the reason.
#include "catenary/web/trip_history.h"

#include <gtest/gtest.h>

#include "../history/history_test_support.h"
#include "catenary/history/history.h"
#include "catenary/history/store.h"
#include "temp_dir.h"

namespace catenary::web {
namespace {

using nlohmann::json;

TEST(TripHistory, ReadsTheStoredTripsTheBaselineAndTheForecast) {
  test::TempDir dir("web-trip-history");
  const std::string file = dir.file("history.sqlite");
  {
    // As the daemon writes it: History (hoist facts in the settings), 8 trips, 3 of them the
    // commissioning baseline; rope 3 drifts by -0.01 per trip (history_test_support.h).
    history::HistoryOptions o;
    o.file = file;
    o.hoist = {7.86, 43.74, 2.25, 10, 0.1};
    o.baseline_trips = 3;
    std::string error;
    auto store = history::Store::open(file, history::OpenMode::kReadWrite, &error);
    ASSERT_TRUE(store) << error;
    for (int i = 0; i < 8; ++i) ASSERT_TRUE(store->add_trip(history::testing::make_trip(i))) << store->error();
    ASSERT_FALSE(store->set_baseline(1, 3, "test", "command", 1).empty()) << store->error();
    store.reset();
    ASSERT_TRUE(history::History::open(o, &error)) << error;  // writes the settings
  }
  const auto reader = make_trip_history(file);
  const json h = reader->trips(5);
  ASSERT_TRUE(h["available"].get<bool>()) << h.dump();
  // The newest 5, oldest first.
  ASSERT_EQ(h["trips"].size(), 5u);
  EXPECT_EQ(h["trips"][0]["id"], 4);
  EXPECT_EQ(h["trips"][4]["id"], 8);
  EXPECT_EQ(h["baseline"], json({1, 2, 3}));
  const json& last = h["trips"][4];
  ASSERT_EQ(last["ropes"].size(), 4u);
  // Rope 3 of trip 8 (i = 7): b = 1 - 0.07; the baseline's mean over i = 0..2 is 1 - 0.01, so
  // the difference is -0.06.
  EXPECT_NEAR(last["ropes"][2]["b_mean"].get<double>(), 0.93, 1e-12);
  EXPECT_NEAR(last["ropes"][2]["d_b"].get<double>(), -0.06, 1e-12);
  // a_2 of sheave 1 at i = 7: 1.07 mm, the groove limit 2 mm; the drum has no a_2.
  ASSERT_EQ(last["grooves"].size(), 5u);
  EXPECT_NEAR(last["grooves"][0]["a2_mm"].get<double>(), 1.07, 1e-12);
  EXPECT_DOUBLE_EQ(last["grooves"][0]["limit_mm"].get<double>(), 2.0);
  EXPECT_TRUE(last["grooves"][4]["a2_mm"].is_null());
  EXPECT_EQ(last["alarms_raised"], json({"imbalance/rope-3"}));
  // The forecast after the newest trip: rope 3 falls 0.01 a trip (a noiseless line).
  ASSERT_TRUE(h["forecast"].is_object()) << h.dump();
  EXPECT_EQ(h["forecast"]["trip_id"], 8);
  EXPECT_NEAR(h["forecast"]["ropes"][2]["b_per_trip"].get<double>(), -0.01, 1e-9);
}

TEST(TripHistory, WithoutAUsableFileItSaysWhy) {
  EXPECT_FALSE(make_trip_history("")->trips(10)["available"].get<bool>());
  const json missing = make_trip_history("/nonexistent/history.sqlite")->trips(10);
  EXPECT_FALSE(missing["available"].get<bool>());
  EXPECT_NE(missing["reason"].get<std::string>().find("/nonexistent/history.sqlite"), std::string::npos) << missing.dump();
  EXPECT_TRUE(missing["trips"].empty());
}

}  // namespace
}  // namespace catenary::web
