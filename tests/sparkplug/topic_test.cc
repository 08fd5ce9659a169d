#include "catenary/sparkplug/topic.h"

#include <gtest/gtest.h>

namespace catenary::sparkplug {
namespace {

TEST(Topic, NodeAndDeviceTopicsHaveTheSpecificationsForm) {
  EXPECT_EQ(format_topic(node_topic(MessageType::kNBirth, "yaoqiao", "catenaryd-main")),
            "spBv1.0/yaoqiao/NBIRTH/catenaryd-main");
  EXPECT_EQ(format_topic(device_topic(MessageType::kDData, "yaoqiao", "catenaryd-main", "main")),
            "spBv1.0/yaoqiao/DDATA/catenaryd-main/main");
  EXPECT_EQ(state_topic("scada"), "spBv1.0/STATE/scada");
}

TEST(Topic, EveryMessageTypeParsesBackToItsParts) {
  for (MessageType t : {MessageType::kNBirth, MessageType::kNDeath, MessageType::kNData, MessageType::kNCmd,
                        MessageType::kDBirth, MessageType::kDDeath, MessageType::kDData, MessageType::kDCmd}) {
    const Topic topic = is_device_message(t) ? device_topic(t, "g", "e", "d") : node_topic(t, "g", "e");
    std::string error;
    const auto back = parse_topic(format_topic(topic), &error);
    ASSERT_TRUE(back) << error;
    EXPECT_EQ(*back, topic) << message_type_name(t);
  }
  std::string error;
  const auto state = parse_topic("spBv1.0/STATE/host 1", &error);
  ASSERT_TRUE(state) << error;
  EXPECT_EQ(state->type, MessageType::kState);
  EXPECT_EQ(state->host_id, "host 1");
}

TEST(Topic, TopicsOfTheWrongFormAreRejectedWithTheReason) {
  const std::pair<const char*, const char*> cases[] = {
      {"spAv1.0/g/NDATA/e", "topic \"spAv1.0/g/NDATA/e\": not in the Sparkplug B namespace (the first level must be \"spBv1.0\")"},
      {"spBv1.0/g/NDATA", "topic \"spBv1.0/g/NDATA\": expected spBv1.0/<group_id>/<message type>/<edge_node_id>[/<device_id>]"},
      {"spBv1.0/g/NRECORD/e", "topic \"spBv1.0/g/NRECORD/e\": unknown message type \"NRECORD\" (NBIRTH, NDEATH, NDATA, NCMD, DBIRTH, DDEATH, DDATA, DCMD)"},
      {"spBv1.0/g/DDATA/e", "topic \"spBv1.0/g/DDATA/e\": DDATA needs a device id: spBv1.0/<group_id>/DDATA/<edge_node_id>/<device_id>"},
      {"spBv1.0/g/NDATA/e/d", "topic \"spBv1.0/g/NDATA/e/d\": NDATA has no device id: spBv1.0/<group_id>/NDATA/<edge_node_id>"},
      {"spBv1.0//NDATA/e", "topic \"spBv1.0//NDATA/e\": the group id is empty"},
      {"spBv1.0/g/NDATA/e+", "topic \"spBv1.0/g/NDATA/e+\": the edge node id contains '+' (reserved in MQTT topics)"},
      {"spBv1.0/STATE", "topic \"spBv1.0/STATE\": a STATE topic is spBv1.0/STATE/<host_id>"},
      {"spBv1.0/STATE/a/b", "topic \"spBv1.0/STATE/a/b\": a STATE topic is spBv1.0/STATE/<host_id>"},
  };
  for (const auto& [topic, message] : cases) {
    std::string error;
    EXPECT_FALSE(parse_topic(topic, &error)) << topic;
    EXPECT_EQ(error, message);
  }
}

TEST(Topic, IdsMustBeUtf8WithoutReservedCharacters) {
  EXPECT_EQ(check_id("Yaoqiao mine"), "");
  EXPECT_EQ(check_id("caf\xc3\xa9"), "");
  EXPECT_EQ(check_id("a/b"), "contains '/' (reserved in MQTT topics)");
  EXPECT_EQ(check_id("#"), "contains '#' (reserved in MQTT topics)");
  EXPECT_EQ(check_id(""), "is empty");
  EXPECT_EQ(check_id("\xc3"), "is not valid UTF-8");
  EXPECT_EQ(check_id("\xed\xa0\x80"), "is not valid UTF-8");  // a surrogate
}

}  // namespace
}  // namespace catenary::sparkplug
