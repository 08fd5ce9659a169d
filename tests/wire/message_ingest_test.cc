#include "catenary/wire/message_ingest.h"

#include <gtest/gtest.h>

namespace catenary::wire {

using namespace catenary::ingest;
namespace {

// The paper's hoist: its topic map and an ingestor of its channels.
TopicMapConfig yaoqiao_topics() {
  TopicMapConfig c;
  c.prefix = "catenary/yaoqiao/main";
  c.rope_count = 4;
  return c;
}

struct Yaoqiao {
  TopicMap topics = *TopicMap::build(yaoqiao_topics(), nullptr);
  Ingestor ingestor{topics.conversions(), BufferOptions{}};
  MessageOutcome in(std::string_view topic, std::string_view payload, double now) {
    return ingest_message(topics, ingestor, topic, payload, now);
  }
  const ChannelBuffer* buffer(ChannelId c) const { return ingestor.buffer(c); }
  IngestCounters counters() const { return ingestor.counters(); }
  std::vector<ChannelHealth> health(const HealthOptions& o, double t) const { return ingestor.health(o, t); }
};

const std::string kSheave4 = "catenary/yaoqiao/main/in/sheave/4/deflection";

TEST(MessageIngest, AGoodMessageLandsInItsChannel) {
  Yaoqiao ing;
  const MessageOutcome o = ing.in(kSheave4, R"({"t0": 1765650000.0, "dt": 0.002, "v": [0.12, null], "seq": 1})",
                                          1765650000.05);
  ASSERT_TRUE(o.accepted) << o.detail;
  ASSERT_NE(o.route, nullptr);
  const ChannelBuffer* b = ing.buffer({ChannelKind::kSheaveDeflection, 4});
  ASSERT_NE(b, nullptr);
  ASSERT_EQ(b->size(), 2u);
  EXPECT_EQ(*b->samples()[0].value, 0.12);
  EXPECT_FALSE(b->samples()[1].value);
  EXPECT_EQ(b->samples()[1].t_s, 1765650000.002);
}

TEST(MessageIngest, EveryRefusalIsCountedWithItsReason) {
  Yaoqiao ing;
  const double now = 1765650001.0;
  EXPECT_EQ(ing.in("catenary/yaoqiao/main/in/nothing", "{}", now).reason, Rejection::kUnknownTopic);
  EXPECT_EQ(ing.in(kSheave4, "7", now).reason, Rejection::kNotObject);
  EXPECT_EQ(ing.in(kSheave4, "{", now).reason, Rejection::kNotJson);
  EXPECT_EQ(ing.in(kSheave4, R"({"t": 1765650000.9, "v": "NaN"})", now).reason, Rejection::kNonFinite);
  EXPECT_TRUE(ing.in(kSheave4, R"({"t0": 1765650000.9, "dt": 0.01, "v": [1], "seq": 5, "x": 1})", now).accepted);
  EXPECT_EQ(ing.in(kSheave4, R"({"t0": 1765650000.9, "dt": 0.01, "v": [1], "seq": 5})", now).reason,
            Rejection::kDuplicate);
  EXPECT_EQ(ing.in(kSheave4, R"({"t0": 1765650000.5, "dt": 0.01, "v": [1], "seq": 6})", now).reason,
            Rejection::kOutOfOrder);
  EXPECT_EQ(ing.in(kSheave4, R"({"t0": 1765650100.0, "dt": 0.01, "v": [1]})", now).reason,
            Rejection::kTooFarFuture);
  const MessageOutcome refused = ing.in(kSheave4, "[]", now);
  EXPECT_EQ(refused.detail, "sheave-4-deflection: expected an object, found an array");

  const IngestCounters c = ing.counters();
  EXPECT_EQ(c.messages, 9u);
  EXPECT_EQ(c.accepted_messages, 1u);
  EXPECT_EQ(c.unknown_field_messages, 1u);
  EXPECT_EQ(c[Rejection::kUnknownTopic], 1u);
  EXPECT_EQ(c[Rejection::kNotObject], 2u);
  EXPECT_EQ(c[Rejection::kNotJson], 1u);
  EXPECT_EQ(c[Rejection::kNonFinite], 1u);
  EXPECT_EQ(c[Rejection::kDuplicate], 1u);
  EXPECT_EQ(c[Rejection::kOutOfOrder], 1u);
  EXPECT_EQ(c[Rejection::kTooFarFuture], 1u);
  EXPECT_EQ(c.total_rejected(), 8u);
  EXPECT_EQ(ing.buffer({ChannelKind::kSheaveDeflection, 4})->counters().messages, 8u);
}

TEST(MessageIngest, HealthOfAllChannelsAtAnEventTime) {
  Yaoqiao ing;
  for (int k = 0; k <= 50; ++k)
    ASSERT_TRUE(ing.in("catenary/yaoqiao/main/in/winder/speed",
                               R"({"t": )" + std::to_string(1765650000 + k / 10.0) + R"(, "v": 9.47})",
                               1765650000 + k / 10.0).accepted);
  const auto health = ing.health(HealthOptions::defaults(), 1765650005.2);
  ASSERT_EQ(health.size(), 16u);
  size_t valid = 0;
  for (const ChannelHealth& h : health) {
    if (h.valid) {
      ++valid;
      EXPECT_EQ(h.name, "winder-speed");
    } else {
      EXPECT_TRUE(h.has(HealthProblemKind::kNeverReceived)) << h.name;
    }
  }
  EXPECT_EQ(valid, 1u);
}

}  // namespace
}  // namespace catenary::wire
