#include "catenary/alarm/alarm_id.h"

#include <gtest/gtest.h>

namespace catenary::alarm {
namespace {

TEST(AlarmId, ContractSubjects) {
  for (const AlarmId& id : {collision_id(3), amplitude_id(1), resonance_id(2),
                            sheave_deflection_id(4), drum_deflection_id(), imbalance_id(2),
                            equalizer_id(1), sensor_id("sheave-4-deflection"), model_id(), forecast_id(3)})
    EXPECT_EQ(check_subject(id), "") << id.text();
}

TEST(AlarmId, MalformedSubjectsAreNamed) {
  EXPECT_EQ(check_subject({AlarmType::kCollision, "catenary-3-5"}),
            "expected a subject of the form catenary-<k>-<k+1>, found \"catenary-3-5\"");
  EXPECT_NE(check_subject({AlarmType::kDeflection, "sheave-0"}), "");
  EXPECT_NE(check_subject({AlarmType::kSensor, "a/b"}), "");
  EXPECT_NE(check_subject({AlarmType::kModel, "other"}), "");
  EXPECT_EQ(check_subject({AlarmType::kForecast, "sheave-2"}),
            "expected a subject of the form rope-<k>, found \"sheave-2\"");
}

TEST(AlarmId, ParsesTypeSlashSubject) {
  std::string error;
  const auto id = parse_id("imbalance/rope-3", &error);
  ASSERT_TRUE(id) << error;
  EXPECT_EQ(*id, imbalance_id(3));
  EXPECT_FALSE(parse_id("tension/rope-3", &error));
  EXPECT_NE(error.find("unknown type"), std::string::npos);
  const auto forecast = parse_id("forecast/rope-12", &error);
  ASSERT_TRUE(forecast) << error;
  EXPECT_EQ(*forecast, forecast_id(12));
  EXPECT_FALSE(parse_id("rope-3", &error));
  EXPECT_FALSE(parse_id("imbalance/cylinder-3", &error));
  EXPECT_EQ(error, "alarm \"imbalance/cylinder-3\": expected a subject of the form rope-<k>, "
                   "found \"cylinder-3\"");
}

}  // namespace
}  // namespace catenary::alarm
