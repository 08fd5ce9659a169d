// estimate/forecast both ways: what the history encodes the pipeline decodes unchanged, null
// for what is not known; a payload that is not a forecast is refused with the field.
#include "catenary/wire/forecast_payload.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace catenary::wire {
namespace {

ForecastPayload two_ropes() {
  ForecastPayload f;
  f.t_s = 1765660000.25;
  f.trip_id = 12;
  ForecastRopePayload a;
  a.rope = 3;
  a.trips_used = 10;
  a.b = 0.8652;
  a.b_per_trip = -0.0149;
  a.b_per_trip_sigma = 0.0001;
  a.b_per_hour = -0.52;
  a.resonance_b = 0.842;
  a.resonance = "f1 = 2 x f_rot (empty)";
  a.trips_to_resonance = 1.5;
  a.trips_to_resonance_sigma = 0.1;
  a.hours_to_resonance = 0.04;
  a.limit_b = 0.9;
  a.trips_to_limit = 0;
  ForecastRopePayload b;
  b.rope = 1;
  b.trips_used = 3;
  b.reason = "3 trips, fewer than 4";
  f.ropes = {a, b};
  return f;
}

TEST(ForecastPayload, WhatIsEncodedIsDecodedUnchangedWithNullsForTheUnknown) {
  const ForecastPayload f = two_ropes();
  const std::string text = encode_forecast(f);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_TRUE(j["ropes"][1]["trips_to_resonance"].is_null());
  EXPECT_TRUE(j["ropes"][0]["reason"].is_null());
  EXPECT_TRUE(j["ropes"][0]["hours_to_resonance_sigma"].is_null());
  std::string why;
  const auto back = decode_forecast(text, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_DOUBLE_EQ(back->t_s, f.t_s);
  EXPECT_EQ(back->trip_id, 12);
  ASSERT_EQ(back->ropes.size(), 2u);
  const ForecastRopePayload& r = back->ropes[0];
  EXPECT_EQ(r.rope, 3);
  EXPECT_EQ(r.trips_used, 10u);
  EXPECT_DOUBLE_EQ(*r.trips_to_resonance, 1.5);
  EXPECT_DOUBLE_EQ(*r.b_per_trip, -0.0149);
  EXPECT_EQ(*r.resonance, "f1 = 2 x f_rot (empty)");
  EXPECT_DOUBLE_EQ(*r.trips_to_limit, 0);
  EXPECT_FALSE(r.hours_to_resonance_sigma);
  EXPECT_FALSE(back->ropes[1].trips_to_resonance);
  EXPECT_EQ(*back->ropes[1].reason, "3 trips, fewer than 4");
}

TEST(ForecastPayload, TheWarningsValueIsTheTripsToResonanceOrFarAwayWithoutOne) {
  const ForecastPayload f = two_ropes();
  EXPECT_DOUBLE_EQ(forecast_alarm_value(f.ropes[0]), 1.5);
  EXPECT_DOUBLE_EQ(forecast_alarm_value(f.ropes[1]), kNotApproachingTrips);
  EXPECT_NE(forecast_alarm_detail(f.ropes[0]).find("1.5"), std::string::npos) << forecast_alarm_detail(f.ropes[0]);
  EXPECT_NE(forecast_alarm_detail(f.ropes[1]).find("fewer than 4"), std::string::npos);
}

TEST(ForecastPayload, APayloadThatIsNotAForecastIsRefusedWithTheField) {
  std::string why;
  EXPECT_FALSE(decode_forecast("[1]", &why));
  EXPECT_EQ(why, "not a JSON object");
  EXPECT_FALSE(decode_forecast(R"({"ropes": []})", &why));
  EXPECT_NE(why.find("\"t\""), std::string::npos) << why;
  EXPECT_FALSE(decode_forecast(R"({"t": 1, "ropes": {}})", &why));
  EXPECT_NE(why.find("\"ropes\""), std::string::npos) << why;
  EXPECT_FALSE(decode_forecast(R"({"t": 1, "ropes": [{"rope": 0}]})", &why));
  EXPECT_NE(why.find("\"rope\""), std::string::npos) << why;
  EXPECT_FALSE(decode_forecast(R"({"t": 1, "ropes": [{"rope": 2, "trips_to_resonance": "soon"}]})", &why));
  EXPECT_EQ(why, "rope 2: \"trips_to_resonance\": expected a number or null");
}

}  // namespace
}  // namespace catenary::wire
