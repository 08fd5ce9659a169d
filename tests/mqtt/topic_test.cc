// Topic names and filters (catenary/mqtt/topic.h) against the rules of MQTT 5 section 4.7.
#include "catenary/mqtt/topic.h"

#include <gtest/gtest.h>

#include <string>

namespace catenary::mqtt {
namespace {

TEST(MqttTopic, FiltersWithWholeLevelWildcardsAreValid) {
  for (const char* f : {"#", "+", "a/#", "a/+/c", "+/+", "catenary/yaoqiao/main/in/#", "/", "a//b"})
    EXPECT_TRUE(is_valid_topic_filter(f)) << f;
}

TEST(MqttTopic, FiltersWithPartialOrMisplacedWildcardsAreInvalid) {
  for (const char* f : {"", "a/#/b", "a#", "a/b#", "a+/b", "a/+b", "##"})
    EXPECT_FALSE(is_valid_topic_filter(f)) << f;
  EXPECT_FALSE(is_valid_topic_filter(std::string(65536, 'a'))) << "longer than 65535 bytes";
  EXPECT_FALSE(is_valid_topic_filter(std::string("a\0b", 3))) << "a NUL byte";
  EXPECT_FALSE(is_valid_topic_filter("\xff\xfe")) << "not UTF-8";
}

TEST(MqttTopic, TopicNamesHaveNoWildcards) {
  EXPECT_TRUE(is_valid_topic_name("catenary/yaoqiao/main/status"));
  for (const char* t : {"", "a/+", "a/#", "#"}) EXPECT_FALSE(is_valid_topic_name(t)) << t;
}

TEST(MqttTopic, MatchingFollowsTheLevels) {
  EXPECT_TRUE(topic_matches("a/+/c", "a/b/c"));
  EXPECT_FALSE(topic_matches("a/+/c", "a/b/d"));
  EXPECT_FALSE(topic_matches("a/+", "a/b/c"));
  EXPECT_TRUE(topic_matches("a/#", "a"));  // '#' also matches the parent level
  EXPECT_TRUE(topic_matches("a/#", "a/b/c"));
  EXPECT_TRUE(topic_matches("catenary/+/main/in/sheave/+/deflection",
                            "catenary/yaoqiao/main/in/sheave/3/deflection"));
  EXPECT_FALSE(topic_matches("#", "$SYS/broker/uptime"));  // wildcards do not reach '$' topics
  EXPECT_TRUE(topic_matches("$SYS/#", "$SYS/broker/uptime"));
  EXPECT_FALSE(topic_matches("a/#/b", "a/x/b")) << "an invalid filter matches nothing";
}

}  // namespace
}  // namespace catenary::mqtt
