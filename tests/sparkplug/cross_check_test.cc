// Cross-checks with an independent codec: payloads encoded here decoded by sparkplug-payload
// (node), and payloads encoded by it decoded here.
#include <gtest/gtest.h>

#include "catenary/sparkplug/payload.h"
#include "node_tool.h"

namespace catenary::sparkplug {
namespace {

using testing::node_decode;
using testing::node_encode;

Metric scalar(std::string name, DataType t, Value v) {
  Metric m;
  m.name = std::move(name);
  m.datatype = t;
  m.value = std::move(v);
  return m;
}

TEST(CrossCheck, ScalarsAndArraysEncodedHereDecodeInSparkplugPayload) {
  REQUIRE_NODE_TOOL();
  Payload p;
  p.timestamp_ms = 1765650000123;
  p.seq = 7;
  Metric d = scalar("rope/2/tension_n", DataType::kDouble, 98765.25);
  d.alias = 12;
  d.timestamp_ms = 1765650000100;
  d.properties = {{"engUnit", DataType::kString, std::string("N")}};
  Metric arr = scalar("in/sheave-1", DataType::kDoubleArray, std::vector<double>{0.1, -2.5, 1e-3});
  arr.properties = {{"dt_s", DataType::kDouble, 0.002}};
  Metric hist = scalar("alarm/x/active", DataType::kBoolean, true);
  hist.is_historical = true;
  p.metrics = {d,
               arr,
               hist,
               scalar("f", DataType::kFloatArray, std::vector<float>{1.5f, -0.25f}),
               scalar("i16", DataType::kInt16Array, std::vector<std::int64_t>{-30000, 30000}),
               scalar("id", DataType::kUInt64, std::uint64_t{18446744073709551615u}),
               scalar("bd", DataType::kInt64, std::int64_t{-2}),
               scalar("i8", DataType::kInt8, std::int64_t{-23}),
               scalar("s", DataType::kString, std::string("unack_active")),
               scalar("n", DataType::kDouble, std::monostate{})};
  std::string error;
  const auto js = node_decode(encode_payload(p), &error);
  ASSERT_TRUE(js) << error;
  EXPECT_EQ((*js)["timestamp"], "1765650000123");
  EXPECT_EQ((*js)["seq"], "7");
  const auto& m = (*js)["metrics"];
  ASSERT_EQ(m.size(), p.metrics.size());
  EXPECT_EQ(m[0]["name"], "rope/2/tension_n");
  EXPECT_EQ(m[0]["alias"], "12");
  EXPECT_EQ(m[0]["timestamp"], "1765650000100");
  EXPECT_EQ(m[0]["datatype"], 10);
  EXPECT_EQ(m[0]["value"], 98765.25);
  EXPECT_EQ(m[0]["properties"]["engUnit"]["value"], "N");
  EXPECT_EQ(m[0]["properties"]["engUnit"]["type"], "String");
  EXPECT_EQ(m[1]["datatype"], 31);
  EXPECT_EQ(m[1]["value"], nlohmann::json::parse("[0.1, -2.5, 0.001]"));
  EXPECT_EQ(m[1]["properties"]["dt_s"]["value"], 0.002);
  EXPECT_EQ(m[2]["isHistorical"], true);
  EXPECT_EQ(m[2]["value"], true);
  EXPECT_EQ(m[3]["value"], nlohmann::json::parse("[1.5, -0.25]"));
  EXPECT_EQ(m[4]["value"], nlohmann::json::parse("[-30000, 30000]"));
  EXPECT_EQ(m[5]["value"], "18446744073709551615");
  EXPECT_EQ(m[6]["value"], "-2");
  EXPECT_EQ(m[7]["value"], -23);
  EXPECT_EQ(m[8]["value"], "unack_active");
  EXPECT_EQ(m[9]["isNull"], true);
  EXPECT_TRUE(m[9]["value"].is_null());
}

TEST(CrossCheck, PayloadsEncodedBySparkplugPayloadDecodeHere) {
  REQUIRE_NODE_TOOL();
  const auto description = nlohmann::json::parse(R"({
    "timestamp": 1765650000500, "seq": 200,
    "metrics": [
      {"name": "bdSeq", "type": "Int64", "value": 17, "timestamp": 1765650000500},
      {"name": "Node Control/Rebirth", "type": "Boolean", "value": false},
      {"name": "pressure", "alias": 3, "type": "Float", "value": 6.5,
       "properties": {"engUnit": {"type": "String", "value": "bar"}}},
      {"name": "deflection", "alias": 4, "type": "DoubleArray", "value": [0.5, -0.25, 2],
       "timestamp": 1765650000000, "properties": {"dt_s": {"type": "Double", "value": 0.002}}},
      {"name": "f32", "type": "FloatArray", "value": [1.5, 3.25]},
      {"name": "flags", "type": "BooleanArray", "value": [true, false, true]},
      {"name": "label", "type": "String", "value": "main"},
      {"name": "nothing", "type": "Double", "value": null}
    ]})");
  std::string error;
  const auto bytes = node_encode(description, &error);
  ASSERT_TRUE(bytes) << error;
  const auto p = decode_payload(*bytes, &error);
  ASSERT_TRUE(p) << error;
  EXPECT_EQ(p->timestamp_ms, 1765650000500u);
  EXPECT_EQ(p->seq, 200u);
  ASSERT_EQ(p->metrics.size(), 8u);
  EXPECT_EQ(p->metrics[0].datatype, DataType::kInt64);
  EXPECT_EQ(p->metrics[0].value, Value(std::int64_t{17}));
  EXPECT_EQ(p->metrics[1].value, Value(false));
  EXPECT_EQ(p->metrics[2].alias, 3u);
  EXPECT_EQ(p->metrics[2].value, Value(6.5f));
  ASSERT_NE(p->metrics[2].property("engUnit"), nullptr);
  EXPECT_EQ(p->metrics[2].property("engUnit")->value, Value(std::string("bar")));
  EXPECT_EQ(p->metrics[3].datatype, DataType::kDoubleArray);
  EXPECT_EQ(p->metrics[3].value, Value(std::vector<double>{0.5, -0.25, 2}));
  EXPECT_EQ(p->metrics[3].timestamp_ms, 1765650000000u);
  EXPECT_EQ(p->metrics[3].property("dt_s")->value, Value(0.002));
  EXPECT_EQ(p->metrics[4].value, Value(std::vector<float>{1.5f, 3.25f}));
  EXPECT_EQ(p->metrics[5].value, Value(std::vector<bool>{true, false, true}));
  EXPECT_EQ(p->metrics[6].value, Value(std::string("main")));
  EXPECT_TRUE(p->metrics[7].is_null());
}

}  // namespace
}  // namespace catenary::sparkplug
