#include "catenary/sparkplug/config.h"

#include <gtest/gtest.h>

namespace catenary::sparkplug {
namespace {

using ingest::ChannelId;
using ingest::ChannelKind;
using Json = nlohmann::json;
using Problems = catenary::json::Problems;

SparkplugOptions read(const Json& section, Problems& problems, std::vector<ChannelSource> channels = {},
                      std::vector<std::string> paths = {}) {
  return read_options(&section, "/sparkplug", "yaoqiao", "main", std::move(channels), paths, problems);
}

TEST(SparkplugConfig, AnAbsentSectionMeansNativeOutputWithIdsFromTheHoist) {
  Problems problems;
  const SparkplugOptions o = read_options(nullptr, "/sparkplug", "yaoqiao", "main", {}, {}, problems);
  EXPECT_TRUE(problems.empty()) << problems.text();
  EXPECT_EQ(o.output, OutputMode::kNative);
  EXPECT_TRUE(o.publishes_native());
  EXPECT_FALSE(o.publishes_sparkplug());
  EXPECT_EQ(o.group_id, "yaoqiao");
  EXPECT_EQ(o.edge_node_id, "catenaryd-main");
  EXPECT_EQ(o.device_id, "main");
  EXPECT_EQ(o.primary_host_id, "");
  EXPECT_EQ(o.reorder_timeout_s, 2);
  EXPECT_EQ(o.rebirth_min_interval_s, 5);
}

TEST(SparkplugConfig, EveryKeyIsRead) {
  Problems problems;
  const SparkplugOptions o = read({{"output", "both"}, {"group_id", "Mine 2"}, {"edge_node_id", "hoist-a"},
                                   {"primary_host_id", "scada"}, {"client_id", "catenaryd-spb"},
                                   {"reorder_timeout_s", 0}, {"rebirth_min_interval_s", 30}},
                                  problems);
  EXPECT_TRUE(problems.empty()) << problems.text();
  EXPECT_EQ(o.output, OutputMode::kBoth);
  EXPECT_TRUE(o.publishes_native() && o.publishes_sparkplug());
  EXPECT_EQ(o.group_id, "Mine 2");
  EXPECT_EQ(o.edge_node_id, "hoist-a");
  EXPECT_EQ(o.primary_host_id, "scada");
  EXPECT_EQ(o.client_id, "catenaryd-spb");
  EXPECT_EQ(o.reorder_timeout_s, 0);
  EXPECT_EQ(o.rebirth_min_interval_s, 30);
  const EdgeNodeOptions e = edge_node_options(o);
  EXPECT_EQ(e.group_id, "Mine 2");
  EXPECT_EQ(e.device_id, "main");
  EXPECT_EQ(e.primary_host_id, "scada");
  EXPECT_EQ(read({{"output", "sparkplug"}}, problems).output, OutputMode::kSparkplug);
}

TEST(SparkplugConfig, ProblemsAreNamedByKeyPath) {
  Problems problems;
  read({{"output", "mqtt"}, {"group_id", "a/b"}, {"edge_node_id", ""}, {"primary_host_id", "h#"},
        {"reorder_timeout_s", -1}, {"primary", "x"}},
       problems);
  const std::vector<std::string> expected = {
      "/sparkplug/output: expected one of \"native\", \"sparkplug\", \"both\", found \"mqtt\"",
      "/sparkplug/reorder_timeout_s: expected a number in [0, 600], found -1",
      "/sparkplug/primary: unknown key",
      "/sparkplug/group_id: the group id \"a/b\" contains '/' (reserved in MQTT topics)",
      "/sparkplug/edge_node_id: the edge node id \"\" is empty",
      "/sparkplug/primary_host_id: the primary host id \"h#\" contains '#' (reserved in MQTT topics)",
  };
  ASSERT_EQ(problems.list().size(), expected.size()) << problems.text();
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_NE(problems.list()[i].find(expected[i].substr(0, 30)), std::string::npos) << problems.list()[i];
  EXPECT_EQ(problems.list()[3], expected[3]);
  EXPECT_EQ(problems.list()[4], expected[4]);
  EXPECT_EQ(problems.list()[5], expected[5]);
}

TEST(SparkplugConfig, AHoistIdThatIsNoSparkplugIdIsNamedWithWhereItCameFrom) {
  Problems problems;
  read_options(nullptr, "/sparkplug", "site+1", "main", {}, {}, problems);
  ASSERT_EQ(problems.list().size(), 1u);
  EXPECT_EQ(problems.list()[0], "/sparkplug/group_id: the group id \"site+1\" contains '+' (reserved in MQTT topics) "
                                "(taken from the hoist file: set it here)");
}

TEST(SparkplugConfig, ChannelSourcesAreReadAndCheckedWhereTheyStand) {
  Problems problems;
  const Json ok = {{"group_id", "site"}, {"edge_node_id", "gw"}, {"device_id", "plc1"}, {"metric", "Sheave 2/Deflection"}};
  const auto a = read_channel_source(ok, "/channels/0/sparkplug", {ChannelKind::kSheaveDeflection, 2}, 0.01, 0, problems);
  ASSERT_TRUE(a) << problems.text();
  EXPECT_EQ(a->source, (MetricSource{"site", "gw", "plc1", "Sheave 2/Deflection"}));
  EXPECT_EQ(a->scale, 0.01);
  // Missing metric, unknown key.
  EXPECT_FALSE(read_channel_source({{"group_id", "site"}, {"edge_node_id", "gw"}, {"name", "x"}}, "/channels/1/sparkplug",
                                   {ChannelKind::kWinderSpeed, 0}, 1, 0, problems));
  EXPECT_EQ(problems.text(), "/channels/1/sparkplug/metric: missing (required)\n/channels/1/sparkplug/name: unknown key "
                             "(allowed here: \"group_id\", \"edge_node_id\", \"device_id\", \"metric\")\n");

  // Two channels on one metric, a zero scale, a bad id: each at its own place.
  Problems p2;
  ChannelSource b = *a;
  b.channel = {ChannelKind::kSheaveDeflection, 3};
  b.scale = 0;
  ChannelSource c = *a;
  c.channel = {ChannelKind::kWinderSpeed, 0};
  c.source = {"site", "gw/x", "", "Speed"};
  const SparkplugOptions o = read(Json::object(), p2, {*a, b, c}, {"/channels/0/sparkplug", "/channels/4/sparkplug", "/channels/7/sparkplug"});
  EXPECT_EQ(p2.text(),
            "/channels/4/scale: expected a finite number other than 0\n"
            "/channels/4/sparkplug/metric: metric \"Sheave 2/Deflection\" feeds sheave-2-deflection already\n"
            "/channels/7/sparkplug/edge_node_id: the edge node id \"gw/x\" contains '/' (reserved in MQTT topics)\n");
  EXPECT_EQ(gateway_options(o).channels.size(), 3u);
}

TEST(SparkplugConfig, ValidOptionsHaveNoProblems) {
  SparkplugOptions o = default_options("yaoqiao", "main");
  o.channels = {{{ChannelKind::kWinderSpeed, 0}, {"site", "gw", "", "Speed"}, 1, 0}};
  EXPECT_TRUE(validate(o).empty());
  o.channels.push_back(o.channels[0]);
  o.channels[1].source.metric = "Other";
  const auto problems = validate(o);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].key, "channels/1/channel");
  EXPECT_EQ(problems[0].what, "winder-speed has a Sparkplug source already (channels/0)");
}

}  // namespace
}  // namespace catenary::sparkplug
