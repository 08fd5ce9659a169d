#include "catenary/sparkplug/gateway_input.h"

#include <gtest/gtest.h>

#include <cmath>

#include "catenary/sparkplug/metric_tree.h"
#include "node_tool.h"

namespace catenary::sparkplug {
namespace {

using ingest::ChannelId;
using ingest::ChannelKind;

constexpr double kT0 = 1765650000.0;
const ChannelId kSheave2{ChannelKind::kSheaveDeflection, 2};
const ChannelId kCylinder1{ChannelKind::kEqualizerPressure, 1};
const ChannelId kSpeed{ChannelKind::kWinderSpeed, 0};

// Sheave 2 from device "plc1" of gateway "gw" (deflection in 0.01 mm steps), cylinder 1 from
// the same device (bar), the winder speed a metric of the edge node itself.
GatewayInputOptions options() {
  GatewayInputOptions o;
  o.channels = {{kSheave2, {"site", "gw", "plc1", "Sheave 2/Deflection"}, 0.01, 0},
                {kCylinder1, {"site", "gw", "plc1", "Cylinder 1/Pressure"}, 0.1, 0},
                {kSpeed, {"site", "gw", "", "Winder/Speed"}, 1, 0}};
  o.reorder_timeout_s = 2;
  o.rebirth_min_interval_s = 5;
  return o;
}

Metric metric(std::optional<std::string> name, std::optional<std::uint64_t> alias, DataType t, Value v,
              std::optional<double> t_s = std::nullopt) {
  Metric m;
  m.name = std::move(name);
  m.alias = alias;
  m.datatype = t;
  m.value = std::move(v);
  if (t_s) m.timestamp_ms = to_ms(*t_s);
  return m;
}

std::string payload(std::vector<Metric> metrics, std::optional<std::uint64_t> seq, double t_s = kT0) {
  Payload p;
  p.timestamp_ms = to_ms(t_s);
  p.seq = seq;
  p.metrics = std::move(metrics);
  return encode_payload(p);
}

std::string nbirth(std::uint64_t bd_seq, std::uint64_t seq = 0) {
  return payload({metric("bdSeq", std::nullopt, DataType::kInt64, std::int64_t(bd_seq)),
                  metric("Node Control/Rebirth", std::nullopt, DataType::kBoolean, false),
                  metric("Winder/Speed", 1, DataType::kFloat, 0.0f)},
                 seq);
}

// Deflection as DoubleArray blocks of 500 Hz declared in the birth; pressure a Float.
std::string dbirth(std::uint64_t seq, std::uint64_t deflection_alias = 10, std::uint64_t pressure_alias = 11) {
  Metric d = metric("Sheave 2/Deflection", deflection_alias, DataType::kDoubleArray, std::vector<double>{});
  d.properties = {{kPeriodProperty, DataType::kDouble, 0.002}, {"engUnit", DataType::kString, std::string("0.01 mm")}};
  return payload({d, metric("Cylinder 1/Pressure", pressure_alias, DataType::kFloat, 0.0f)}, seq);
}

std::string ndeath(std::uint64_t bd_seq) {
  return payload({metric("bdSeq", std::nullopt, DataType::kInt64, std::int64_t(bd_seq))}, std::nullopt);
}

const char* kNBirth = "spBv1.0/site/NBIRTH/gw";
const char* kNDeath = "spBv1.0/site/NDEATH/gw";
const char* kNData = "spBv1.0/site/NDATA/gw";
const char* kDBirth = "spBv1.0/site/DBIRTH/gw/plc1";
const char* kDData = "spBv1.0/site/DDATA/gw/plc1";
const char* kDDeath = "spBv1.0/site/DDEATH/gw/plc1";

// A metric in DATA form: alias and value, no name or datatype.
Metric data_metric(std::uint64_t alias, DataType t, Value v, double t_s) {
  Metric m = metric(std::nullopt, alias, t, std::move(v), t_s);
  m.send_datatype = false;
  return m;
}

GatewayInput born(std::uint64_t bd = 3) {
  GatewayInput in(options());
  EXPECT_TRUE(in.on_message(kNBirth, nbirth(bd, 0), kT0).publications.empty());
  EXPECT_TRUE(in.on_message(kDBirth, dbirth(1), kT0).publications.empty());
  return in;
}

bool is_rebirth_request(const Publication& p) {
  std::string error;
  const auto d = decode_payload(p.payload, &error);
  return p.topic == "spBv1.0/site/NCMD/gw" && p.qos == 0 && !p.retain && d && !d->seq && d->timestamp_ms &&
         d->metrics.size() == 1 && d->metrics[0].name == "Node Control/Rebirth" && d->metrics[0].value == Value(true);
}

TEST(GatewayInput, SubscribesToTheBirthsDataAndDeathsOfWhatItReads) {
  const GatewayInput in(options());
  std::vector<std::string> topics;
  for (const auto& s : in.subscriptions()) {
    topics.push_back(s.topic);
    EXPECT_EQ(s.qos, 1);
  }
  EXPECT_EQ(topics, (std::vector<std::string>{kNBirth, kNDeath, kNData, kDBirth, kDDeath, kDData}));
}

TEST(GatewayInput, ArraysBecomeBlocksInChannelUnitsAtTheMetricsTimestamps) {
  GatewayInput in = born();
  const GatewayOutput out = in.on_message(
      kDData,
      payload({data_metric(10, DataType::kDoubleArray, std::vector<double>{100, -50, 25}, kT0 + 0.25),
               data_metric(11, DataType::kFloat, 64.5f, kT0 + 0.3)},
              2),
      kT0 + 0.4);
  EXPECT_TRUE(out.problems.empty()) << out.problems[0];
  ASSERT_EQ(out.blocks.size(), 2u);
  const ChannelBlock& d = out.blocks[0];
  EXPECT_EQ(d.channel, kSheave2);
  EXPECT_DOUBLE_EQ(d.block.t0_s, kT0 + 0.25);  // ms timestamps: exact to 1 ms
  EXPECT_EQ(d.block.dt_s, 0.002);               // the birth's period
  ASSERT_EQ(d.block.values.size(), 3u);
  EXPECT_DOUBLE_EQ(*d.block.values[0], 1.0);     // 100 x 0.01 mm
  EXPECT_DOUBLE_EQ(*d.block.values[1], -0.5);
  EXPECT_DOUBLE_EQ(*d.block.values[2], 0.25);
  EXPECT_FALSE(d.block.seq);  // Sparkplug's seq counts the node's messages, not the channel's
  EXPECT_EQ(out.blocks[1].channel, kCylinder1);
  EXPECT_DOUBLE_EQ(*out.blocks[1].block.values[0], 6.45);  // 64.5 bar in MPa
  EXPECT_EQ(out.blocks[1].block.dt_s, 0.0);

  // A period in the data message wins over the birth's; a null value is a missing sample.
  Metric faster = data_metric(10, DataType::kDoubleArray, std::vector<double>{1, 2}, kT0 + 1);
  faster.properties = {{kPeriodProperty, DataType::kDouble, 0.001}};
  const GatewayOutput more = in.on_message(
      kDData, payload({faster, data_metric(11, DataType::kFloat, std::monostate{}, kT0 + 1)}, 3), kT0 + 1);
  ASSERT_EQ(more.blocks.size(), 2u);
  EXPECT_EQ(more.blocks[0].block.dt_s, 0.001);
  ASSERT_EQ(more.blocks[1].block.values.size(), 1u);
  EXPECT_FALSE(more.blocks[1].block.values[0]);
  // A node-level metric.
  const GatewayOutput speed = in.on_message(kNData, payload({data_metric(1, DataType::kFloat, 9.5f, kT0 + 2)}, 4), kT0 + 2);
  ASSERT_EQ(speed.blocks.size(), 1u);
  EXPECT_EQ(speed.blocks[0].channel, kSpeed);
  EXPECT_EQ(*speed.blocks[0].block.values[0], 9.5);
}

TEST(GatewayInput, ANanOrAnInfinityIsAMissingSample) {
  GatewayInput in = born();
  const GatewayOutput out = in.on_message(
      kDData, payload({data_metric(10, DataType::kDoubleArray, std::vector<double>{std::nan(""), HUGE_VAL, -HUGE_VAL, 7}, kT0)}, 2),
      kT0);
  ASSERT_EQ(out.blocks.size(), 1u);
  const auto& v = out.blocks[0].block.values;
  ASSERT_EQ(v.size(), 4u);
  EXPECT_FALSE(v[0]);
  EXPECT_FALSE(v[1]);
  EXPECT_FALSE(v[2]);
  EXPECT_DOUBLE_EQ(*v[3], 0.07);
}

TEST(GatewayInput, AnArrayWithoutAPeriodIsDroppedAndSaysWhy) {
  GatewayInput in(options());
  in.on_message(kNBirth, nbirth(0), kT0);
  in.on_message(kDBirth, payload({metric("Sheave 2/Deflection", 10, DataType::kDoubleArray, std::vector<double>{})}, 1), kT0);
  const GatewayOutput out =
      in.on_message(kDData, payload({data_metric(10, DataType::kDoubleArray, std::vector<double>{1, 2}, kT0)}, 2), kT0);
  EXPECT_TRUE(out.blocks.empty());
  ASSERT_EQ(out.problems.size(), 1u);
  EXPECT_EQ(out.problems[0], "metric \"Sheave 2/Deflection\" of site/gw/plc1: an array of 2 samples without the sample "
                             "period (property \"dt_s\")");
}

TEST(GatewayInput, ANewBirthRemapsTheAliases) {
  GatewayInput in = born();
  // Rebirth: the aliases swap.
  in.on_message(kNBirth, nbirth(3, 0), kT0 + 5);
  in.on_message(kDBirth, dbirth(1, 11, 10), kT0 + 5);
  const GatewayOutput out = in.on_message(kDData, payload({data_metric(10, DataType::kFloat, 50.0f, kT0 + 6)}, 2), kT0 + 6);
  ASSERT_EQ(out.blocks.size(), 1u);
  EXPECT_EQ(out.blocks[0].channel, kCylinder1);
}

TEST(GatewayInput, DataItCannotPlaceAsksForARebirthAtMostOncePerInterval) {
  GatewayInput in(options());
  // No NBIRTH yet.
  GatewayOutput out = in.on_message(kDData, payload({data_metric(10, DataType::kFloat, 1.0f, kT0)}, 7), kT0);
  ASSERT_EQ(out.publications.size(), 1u);
  EXPECT_TRUE(is_rebirth_request(out.publications[0]));
  EXPECT_TRUE(in.on_message(kNData, payload({data_metric(1, DataType::kFloat, 1.0f, kT0)}, 8), kT0 + 1).publications.empty());
  // Born, then an alias the birth did not have.
  in.on_message(kNBirth, nbirth(0), kT0 + 2);
  in.on_message(kDBirth, dbirth(1), kT0 + 2);
  out = in.on_message(kDData, payload({data_metric(99, DataType::kFloat, 1.0f, kT0 + 6)}, 2), kT0 + 6);
  ASSERT_EQ(out.publications.size(), 1u);
  EXPECT_TRUE(is_rebirth_request(out.publications[0]));
  EXPECT_EQ(in.counters().rebirth_requests, 2u);
  // A DDEATH, then DDATA before the device's next DBIRTH.
  in.on_message(kDDeath, payload({}, 3), kT0 + 7);
  out = in.on_message(kDData, payload({data_metric(10, DataType::kFloat, 1.0f, kT0 + 12)}, 4), kT0 + 12);
  ASSERT_EQ(out.publications.size(), 1u);
  EXPECT_TRUE(out.blocks.empty());
}

// tck-id-operational-behavior-edge-node-termination-host-action-ndeath-*: at once, at the
// receive time, only for the NDEATH of the session (bdSeq of its NBIRTH).
TEST(GatewayInput, TheDeathOfTheSessionMakesItsChannelsStaleAtOnce) {
  GatewayInput in = born(7);
  // The will of an earlier connection, delivered late.
  GatewayOutput out = in.on_message(kNDeath, ndeath(6), kT0 + 10);
  EXPECT_TRUE(out.stale.empty());
  EXPECT_EQ(out.problems.size(), 1u);
  out = in.on_message(kNDeath, ndeath(7), kT0 + 11);
  ASSERT_EQ(out.stale.size(), 3u);
  for (const auto& s : out.stale) {
    EXPECT_EQ(s.t_s, kT0 + 11);
    EXPECT_EQ(s.reason, "NDEATH of site/gw");
  }
  // Data after the death needs a new birth.
  out = in.on_message(kDData, payload({data_metric(10, DataType::kFloat, 1.0f, kT0 + 12)}, 2), kT0 + 12);
  EXPECT_TRUE(out.blocks.empty());
  EXPECT_EQ(out.publications.size(), 1u);
}

TEST(GatewayInput, ADeviceDeathMakesOnlyItsChannelsStaleAtItsTimestamp) {
  GatewayInput in = born();
  const GatewayOutput out = in.on_message(kDDeath, payload({}, 2, kT0 + 20.5), kT0 + 21);
  ASSERT_EQ(out.stale.size(), 2u);
  EXPECT_EQ(out.stale[0].channel, kSheave2);
  EXPECT_EQ(out.stale[1].channel, kCylinder1);
  EXPECT_DOUBLE_EQ(out.stale[0].t_s, kT0 + 20.5);
  // The node's own metric is still live.
  EXPECT_EQ(in.on_message(kNData, payload({data_metric(1, DataType::kFloat, 2.0f, kT0 + 22)}, 3), kT0 + 22).blocks.size(), 1u);
}

TEST(GatewayInput, AMissingSequenceNumberMayComeLateWithinTheReorderTimeout) {
  GatewayInput in = born();  // seq 0, 1
  auto ddata = [](std::uint64_t seq, double t) {
    return payload({data_metric(11, DataType::kFloat, float(seq), t)}, seq, t);
  };
  EXPECT_TRUE(in.on_message(kDData, ddata(3, kT0 + 1), kT0 + 1).publications.empty());  // 2 is missing
  EXPECT_TRUE(in.on_message(kDData, ddata(2, kT0 + 1.5), kT0 + 1.5).publications.empty());  // late, in time
  EXPECT_TRUE(in.tick(kT0 + 10).publications.empty());
  EXPECT_TRUE(in.on_message(kDData, ddata(5, kT0 + 11), kT0 + 11).publications.empty());  // 4 is missing
  EXPECT_TRUE(in.tick(kT0 + 12.5).publications.empty());
  const GatewayOutput out = in.tick(kT0 + 13.1);
  ASSERT_EQ(out.publications.size(), 1u);
  EXPECT_TRUE(is_rebirth_request(out.publications[0]));
  EXPECT_EQ(in.counters().seq_gaps, 1u);
  // The counter wraps: 255 -> 0 is in order.
  GatewayInput wrap(options());
  wrap.on_message(kNBirth, nbirth(0, 254), kT0);
  wrap.on_message(kDBirth, dbirth(255), kT0);
  EXPECT_TRUE(wrap.on_message(kDData, ddata(0, kT0 + 1), kT0 + 1).publications.empty());
  EXPECT_TRUE(wrap.tick(kT0 + 100).publications.empty());
}

TEST(GatewayInput, LosingTheConnectionMakesEveryChannelStale) {
  GatewayInput in = born();
  const GatewayOutput out = in.on_connection_lost(kT0 + 30);
  EXPECT_EQ(out.stale.size(), 3u);
  EXPECT_EQ(in.on_message(kDData, payload({data_metric(11, DataType::kFloat, 1.0f, kT0 + 31)}, 2), kT0 + 31).publications.size(), 1u);
}

TEST(GatewayInput, BadMessagesAreCountedAndNamed) {
  GatewayInput in = born();
  EXPECT_EQ(in.on_message(kDData, "\x12\xff", kT0).problems.size(), 1u);
  EXPECT_EQ(in.on_message("spBv1.0/site/DDATA", "", kT0).problems.size(), 1u);
  EXPECT_EQ(in.on_message("spBv1.0/other/NDATA/gw", payload({}, 1), kT0).problems.size(), 1u);
  EXPECT_EQ(in.counters().bad_messages, 3u);
  // A string where the birth declared a Float (the DATA message carries no datatype).
  const GatewayOutput out = in.on_message(kDData, payload({data_metric(11, DataType::kString, std::string("6"), kT0)}, 2), kT0);
  EXPECT_TRUE(out.blocks.empty());
  ASSERT_EQ(out.problems.size(), 1u);
  EXPECT_EQ(out.problems[0], "metric \"Cylinder 1/Pressure\" of site/gw/plc1: a Float cannot hold a string value");
}

// A gateway's messages written by sparkplug-payload (the Eclipse Tahu JavaScript codec).
TEST(CrossCheck, AGatewayWrittenBySparkplugPayloadFeedsTheChannels) {
  REQUIRE_NODE_TOOL();
  const auto nb = nlohmann::json::parse(R"({"timestamp": 1765650000000, "seq": 0, "metrics": [
      {"name": "bdSeq", "type": "Int64", "value": 4},
      {"name": "Node Control/Rebirth", "type": "Boolean", "value": false},
      {"name": "Winder/Speed", "alias": 1, "type": "Double", "value": 0}]})");
  const auto db = nlohmann::json::parse(R"({"timestamp": 1765650000000, "seq": 1, "metrics": [
      {"name": "Sheave 2/Deflection", "alias": 10, "type": "FloatArray", "value": [],
       "properties": {"dt_s": {"type": "Double", "value": 0.002}}},
      {"name": "Cylinder 1/Pressure", "alias": 11, "type": "Float", "value": 60}]})");
  const auto dd = nlohmann::json::parse(R"({"timestamp": 1765650000600, "seq": 2, "metrics": [
      {"alias": 10, "type": "FloatArray", "value": [150, -25.5, 0.5, 12], "timestamp": 1765650000500},
      {"alias": 11, "type": "Float", "value": 61.5, "timestamp": 1765650000550}]})");
  const auto death = nlohmann::json::parse(R"({"timestamp": 1765650000000, "metrics": [
      {"name": "bdSeq", "type": "Int64", "value": 4}]})");
  std::string error;
  GatewayInput in(options());
  for (const auto& [topic, desc] : {std::pair{kNBirth, nb}, {kDBirth, db}}) {
    const auto bytes = testing::node_encode(desc, &error);
    ASSERT_TRUE(bytes) << error;
    EXPECT_TRUE(in.on_message(topic, *bytes, kT0).problems.empty());
  }
  const auto bytes = testing::node_encode(dd, &error);
  ASSERT_TRUE(bytes) << error;
  const GatewayOutput out = in.on_message(kDData, *bytes, kT0 + 1);
  EXPECT_TRUE(out.problems.empty()) << out.problems.front();
  ASSERT_EQ(out.blocks.size(), 2u);
  EXPECT_DOUBLE_EQ(out.blocks[0].block.t0_s, 1765650000.5);
  EXPECT_EQ(out.blocks[0].block.dt_s, 0.002);
  ASSERT_EQ(out.blocks[0].block.values.size(), 4u);
  EXPECT_DOUBLE_EQ(*out.blocks[0].block.values[0], 1.5);
  EXPECT_DOUBLE_EQ(*out.blocks[0].block.values[1], -0.255);
  EXPECT_DOUBLE_EQ(*out.blocks[1].block.values[0], 6.15);
  const auto death_bytes = testing::node_encode(death, &error);
  ASSERT_TRUE(death_bytes) << error;
  EXPECT_EQ(in.on_message(kNDeath, *death_bytes, kT0 + 2).stale.size(), 3u);
}

}  // namespace
}  // namespace catenary::sparkplug
