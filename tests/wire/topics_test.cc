#include "catenary/wire/topics.h"

#include <gtest/gtest.h>

namespace catenary::wire {
namespace {

using ingest::ChannelKind;

TEST(Topics, InputPathsFollowTheContract) {
  EXPECT_EQ(input_path({ChannelKind::kSheaveDeflection, 4}), "in/sheave/4/deflection");
  EXPECT_EQ(input_path({ChannelKind::kDrumDeflection, 0}), "in/drum/deflection");
  EXPECT_EQ(input_path({ChannelKind::kEqualizerPressure, 2}), "in/equalizer/2/pressure");
  EXPECT_EQ(input_path({ChannelKind::kWinderSpeed, 0}), "in/winder/speed");
  EXPECT_EQ(input_path({ChannelKind::kWinderPosition, 0}), "in/winder/position");
  EXPECT_EQ(input_path({ChannelKind::kWinderPayload, 0}), "in/winder/payload");
  EXPECT_EQ(input_path({ChannelKind::kCatenaryTransverse, 3}), "in/catenary/3/transverse");
}

TEST(Topics, AlarmStatePathsFollowTheContract) {
  EXPECT_EQ(alarm_state_path(alarm::collision_id(3)), "alarm/collision/catenary-3-4");
  EXPECT_EQ(alarm_state_path(alarm::amplitude_id(1)), "alarm/amplitude/catenary-1");
  EXPECT_EQ(alarm_state_path(alarm::resonance_id(2)), "alarm/resonance/catenary-2");
  EXPECT_EQ(alarm_state_path(alarm::sheave_deflection_id(4)), "alarm/deflection/sheave-4");
  EXPECT_EQ(alarm_state_path(alarm::drum_deflection_id()), "alarm/deflection/drum");
  EXPECT_EQ(alarm_state_path(alarm::imbalance_id(2)), "alarm/imbalance/rope-2");
  EXPECT_EQ(alarm_state_path(alarm::equalizer_id(1)), "alarm/equalizer/cylinder-1");
  EXPECT_EQ(alarm_state_path(alarm::sensor_id("sheave-4-deflection")), "alarm/sensor/sheave-4-deflection");
  EXPECT_EQ(alarm_state_path(alarm::model_id()), "alarm/model/prediction");
  EXPECT_EQ(alarm_state_path(alarm::forecast_id(3)), "alarm/forecast/rope-3");
}

TEST(Topics, EstimateAndPredictionPaths) {
  EXPECT_EQ(groove_estimate_path(0), "estimate/groove/drum");
  EXPECT_EQ(groove_estimate_path(6), "estimate/groove/sheave-6");
  EXPECT_EQ(modal_estimate_path(5), "estimate/modal/catenary-5");
  EXPECT_EQ(prediction_path(2), "prediction/catenary-2");
  EXPECT_EQ(collision_prediction_path(5), "prediction/collision/catenary-5-6");
}

TEST(Topics, FullTopicsJoinThePrefixOnce) {
  const Topics t("catenary/yaoqiao/main");
  EXPECT_EQ(t.full(kStatusPath), "catenary/yaoqiao/main/status");
  EXPECT_EQ(Topics("site/").full("status"), "site/status");
  EXPECT_EQ(Topics("").full("status"), "status");
  EXPECT_EQ(t.command_filter(), "catenary/yaoqiao/main/cmd/#");
}

TEST(Topics, CommandNamesAreFoundOnlyUnderThePrefix) {
  const Topics t("catenary/yaoqiao/main");
  EXPECT_EQ(t.command_name("catenary/yaoqiao/main/cmd/alarm/ack"), "alarm/ack");
  EXPECT_FALSE(t.command_name("catenary/yaoqiao/main/in/winder/speed"));
  EXPECT_FALSE(t.command_name("catenary/yaoqiao/mainx/cmd/alarm/ack"));
  EXPECT_FALSE(t.command_name("catenary/yaoqiao/cmd/alarm/ack"));
  EXPECT_EQ(t.path_of("catenary/yaoqiao/main/estimate/tension"), "estimate/tension");
  EXPECT_FALSE(t.path_of("catenary/yaoqiao/main"));
}

}  // namespace
}  // namespace catenary::wire
