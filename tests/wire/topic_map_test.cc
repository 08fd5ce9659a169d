#include "catenary/wire/topic_map.h"

#include <gtest/gtest.h>

#include "catenary/ingest/ingestor.h"
#include "catenary/wire/message_ingest.h"

namespace catenary::wire {
namespace {

using namespace catenary::ingest;

TopicMapConfig yaoqiao() {
  TopicMapConfig c;
  c.prefix = "catenary/yaoqiao/main";
  c.rope_count = 4;
  return c;
}

TEST(Channel, NamesFollowTheContract) {
  EXPECT_EQ(channel_name({ChannelKind::kSheaveDeflection, 4}), "sheave-4-deflection");
  EXPECT_EQ(channel_name({ChannelKind::kDrumDeflection, 0}), "drum-deflection");
  EXPECT_EQ(channel_name({ChannelKind::kEqualizerPressure, 2}), "cylinder-2-pressure");
  EXPECT_EQ(channel_name({ChannelKind::kWinderSpeed, 0}), "winder-speed");
  EXPECT_EQ(channel_name({ChannelKind::kCatenaryTransverse, 3}), "catenary-3-transverse");
  EXPECT_STREQ(unit_of(ChannelKind::kEqualizerPressure), "MPa");
}

TEST(TopicMap, DefaultTopicsOfAFourRopeHoist) {
  std::string error;
  const auto map = TopicMap::build(yaoqiao(), &error);
  ASSERT_TRUE(map) << error;
  EXPECT_EQ(map->size(), 16u);  // 4 sheaves, drum, 4 cylinders, speed, position, payload, 4 catenaries
  const Route* r = map->find("catenary/yaoqiao/main/in/sheave/4/deflection");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->channel, (ChannelId{ChannelKind::kSheaveDeflection, 4}));
  EXPECT_EQ(r->scale, 1.0);
  ASSERT_NE(map->find("catenary/yaoqiao/main/in/drum/deflection"), nullptr);
  ASSERT_NE(map->find("catenary/yaoqiao/main/in/catenary/1/transverse"), nullptr);
  EXPECT_EQ(map->find("catenary/yaoqiao/main/in/sheave/5/deflection"), nullptr);
  EXPECT_EQ(map->find("catenary/yaoqiao/main/in/sheave/4/deflection/"), nullptr);
  EXPECT_EQ(map->find(""), nullptr);
  for (size_t i = 0; i < map->size(); ++i) EXPECT_EQ(map->routes()[i].slot, i);
}

TEST(TopicMap, OverridesMapAGatewaysTopicsAndUnits) {
  TopicMapConfig c = yaoqiao();
  // A gateway publishing cylinder 2 in bar on its own topic: MPa = bar * 0.1.
  c.overrides.push_back({{ChannelKind::kEqualizerPressure, 2}, "plc7/hyd/p2_bar", true, 0.1, 0});
  c.overrides.push_back({{ChannelKind::kWinderSpeed, 0}, "in/winder/speed_cm", false, 0.01, 0});
  std::string error;
  auto map = TopicMap::build(c, &error);
  ASSERT_TRUE(map) << error;
  EXPECT_EQ(map->find("catenary/yaoqiao/main/in/equalizer/2/pressure"), nullptr);
  const Route* p2 = map->find("plc7/hyd/p2_bar");
  ASSERT_NE(p2, nullptr);
  EXPECT_EQ(p2->channel, (ChannelId{ChannelKind::kEqualizerPressure, 2}));
  ASSERT_NE(map->find("catenary/yaoqiao/main/in/winder/speed_cm"), nullptr);

  Ingestor ingestor(map->conversions(), BufferOptions{});
  const Route* route = map->find("plc7/hyd/p2_bar");
  ASSERT_NE(route, nullptr);
  SampleBlock raw;
  raw.t0_s = 1765650000.0;
  raw.dt_s = 0.01;
  raw.values = {64.4, std::nullopt};
  ASSERT_TRUE(ingestor.push(route->slot, raw, std::nullopt).accepted);
  const ChannelBuffer& b = ingestor.buffer(route->slot);
  EXPECT_DOUBLE_EQ(*b.samples()[0].value, 6.44);
  EXPECT_FALSE(b.samples()[1].value.has_value());
}

TEST(TopicMap, BadOverridesAreRefusedWithAMessage) {
  std::string error;
  TopicMapConfig c = yaoqiao();
  c.overrides.push_back({{ChannelKind::kSheaveDeflection, 5}, "", false, 1, 0});
  EXPECT_FALSE(TopicMap::build(c, &error));
  EXPECT_EQ(error, "override for sheave-5-deflection: no such channel on this hoist");

  c = yaoqiao();
  c.overrides.push_back({{ChannelKind::kSheaveDeflection, 1}, "in/sheave/2/deflection", false, 1, 0});
  EXPECT_FALSE(TopicMap::build(c, &error));
  EXPECT_NE(error.find("used by both"), std::string::npos) << error;

  c = yaoqiao();
  c.overrides.push_back({{ChannelKind::kDrumDeflection, 0}, "", false, 0, 0});
  EXPECT_FALSE(TopicMap::build(c, &error));

  c = yaoqiao();
  c.rope_count = 0;
  EXPECT_FALSE(TopicMap::build(c, &error));
}

TEST(Ingestor, UnknownTopicsAreCountedNotErrors) {
  const TopicMap map = *TopicMap::build(yaoqiao(), nullptr);
  Ingestor ingestor(map.conversions(), BufferOptions{});
  EXPECT_FALSE(ingest_message(map, ingestor, "catenary/yaoqiao/main/in/sheave/9/deflection", "{}", 0).accepted);
  EXPECT_FALSE(ingest_message(map, ingestor, "something/else", "{}", 0).accepted);
  EXPECT_EQ(ingestor.counters()[Rejection::kUnknownTopic], 2u);
  EXPECT_EQ(ingestor.counters().messages, 2u);
}

}  // namespace
}  // namespace catenary::wire
