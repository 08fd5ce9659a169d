// The prediction and advisory payloads as docs/interface.md states them.
#include "catenary/wire/prediction_payloads.h"

#include <gtest/gtest.h>

#include <limits>

namespace catenary::wire {
namespace {

TEST(PredictionPayload, SaysWhichTripProfileGaveTheMaximum) {
  CatenaryPredictionPayload p;
  p.ok = true;
  p.max_amplitude_mm = 6.5;
  p.phase_of_max = "cruise";
  p.trip = PredictedTripPayload{1, 3, "observed", "observed 6.00 m/s up 670 m empty",
                                {670, 6.0, 0.7, 0.8, model::TripDirection::kAscending}, model::Load::kEmpty, 0};
  const nlohmann::json j = prediction_json(p, 100);
  EXPECT_EQ(j["phase_of_max"], "cruise");
  const auto& t = j["trip"];
  EXPECT_EQ(t["index"], 1);
  EXPECT_EQ(t["of"], 3);
  EXPECT_EQ(t["source"], "observed");
  EXPECT_EQ(t["cruise_speed_m_per_s"], 6.0);
  EXPECT_EQ(t["acceleration_m_per_s2"], 0.7);
  EXPECT_EQ(t["deceleration_m_per_s2"], 0.8);
  EXPECT_EQ(t["distance_m"], 670);
  EXPECT_EQ(t["direction"], "up");
  EXPECT_EQ(t["load"], "empty");
  // Without a profile (a failed prediction) there is no trip object.
  EXPECT_FALSE(prediction_json(CatenaryPredictionPayload{}, 100).contains("trip"));
}

TEST(AdvisoryPayload, RowsPairsAndSafeRangesInTheirUnits) {
  model::SpeedEnvelope e;
  e.ok = true;
  e.speeds_m_per_s = {5.0};
  model::EnvelopeRow row;
  row.speed_m_per_s = 5.0;
  row.load = model::Load::kFull;
  row.catenary_max_m = {0.004, std::numeric_limits<double>::infinity()};
  row.worst_imbalance = {0.9, 1.1};
  row.pair_sum_m = {0.035};
  e.rows = {row};
  e.safe_speeds = {{0.5, 4.5}};
  e.advisory_speed_m_per_s = 4.5;
  e.safe_imbalance = {{1, {{0.95, 1.2}}}};
  AdvisoryPayload p;
  p.clear_spacing_mm = 350;
  p.present_speed_m_per_s = 4.5;
  p.catenaries = {1, 2};
  const nlohmann::json j = advisory_json(p, e, 10);
  ASSERT_EQ(j["rows"].size(), 1u);
  const auto& r = j["rows"][0];
  EXPECT_EQ(r["load"], "full");
  EXPECT_DOUBLE_EQ(r["max_amp_mm"][0].get<double>(), 4.0);
  EXPECT_TRUE(r["max_amp_mm"][1].is_null());  // +inf: the critical speed
  EXPECT_DOUBLE_EQ(r["pair_pct"][0].get<double>(), 10.0);  // 35 mm of 350 mm
  EXPECT_EQ(j["safe_speeds_m_per_s"][0][1], 4.5);
  EXPECT_EQ(j["safe_b"][0]["catenary"], 1);
  EXPECT_EQ(j["safe_b"][0]["ranges"][0][0], 0.95);
  EXPECT_EQ(j["catenaries"][1], 2);
}

}  // namespace
}  // namespace catenary::wire
