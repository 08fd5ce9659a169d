#include "catenary/sparkplug/payload.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "wire_bytes.h"

namespace catenary::sparkplug {
namespace {

using testing::field_bytes;
using testing::field_varint;
using testing::metric_field;

Metric scalar(std::string name, DataType t, Value v) {
  Metric m;
  m.name = std::move(name);
  m.datatype = t;
  m.value = std::move(v);
  return m;
}

Payload round_trip(const Payload& p) {
  std::string error;
  const std::string bytes = encode_payload(p, &error);
  EXPECT_TRUE(error.empty()) << error;
  auto back = decode_payload(bytes, &error);
  EXPECT_TRUE(back) << error;
  return back.value_or(Payload{});
}

Bytes hex(std::initializer_list<int> bytes) {
  Bytes out;
  for (int b : bytes) out.push_back(static_cast<std::uint8_t>(b));
  return out;
}

TEST(Payload, EveryScalarTypeKeepsItsValueAtTheEdgesOfItsRange) {
  Payload p;
  p.timestamp_ms = 1765650000123;
  p.seq = 255;
  p.metrics = {
      scalar("i8", DataType::kInt8, std::int64_t{-128}),
      scalar("i16", DataType::kInt16, std::int64_t{32767}),
      scalar("i32", DataType::kInt32, std::int64_t{std::numeric_limits<std::int32_t>::min()}),
      scalar("i64", DataType::kInt64, std::int64_t{std::numeric_limits<std::int64_t>::min()}),
      scalar("u8", DataType::kUInt8, std::uint64_t{255}),
      scalar("u16", DataType::kUInt16, std::uint64_t{65535}),
      scalar("u32", DataType::kUInt32, std::uint64_t{4294967295u}),
      scalar("u64", DataType::kUInt64, std::uint64_t{std::numeric_limits<std::uint64_t>::max()}),
      scalar("f", DataType::kFloat, 1.25f),
      scalar("d", DataType::kDouble, -2.0e-300),
      scalar("b", DataType::kBoolean, true),
      scalar("s", DataType::kString, std::string("gr\xc3\xbc\xc3\x9f")),
      scalar("t", DataType::kDateTime, std::uint64_t{1765650000000}),
      scalar("x", DataType::kText, std::string("text")),
      scalar("id", DataType::kUUID, std::string("0f8fad5b-d9cb-469f-a165-70867728950e")),
      scalar("raw", DataType::kBytes, hex({0, 1, 0xff})),
  };
  const Payload back = round_trip(p);
  EXPECT_EQ(back.timestamp_ms, p.timestamp_ms);
  EXPECT_EQ(back.seq, p.seq);
  ASSERT_EQ(back.metrics.size(), p.metrics.size());
  for (size_t i = 0; i < p.metrics.size(); ++i) {
    SCOPED_TRACE(*p.metrics[i].name);
    EXPECT_EQ(back.metrics[i].name, p.metrics[i].name);
    EXPECT_EQ(back.metrics[i].datatype, p.metrics[i].datatype);
    EXPECT_EQ(back.metrics[i].value, p.metrics[i].value);
  }
}

TEST(Payload, MetricFieldsAndPropertiesSurviveTheRoundTrip) {
  Metric m = scalar("rope/1/tension_n", DataType::kDouble, 112345.5);
  m.alias = 42;
  m.timestamp_ms = 1765650000999;
  m.is_historical = true;
  m.properties = {{"engUnit", DataType::kString, std::string("N")},
                  {"dt_s", DataType::kDouble, 0.002},
                  {"Quality", DataType::kInt32, std::int64_t{192}},
                  {"missing", DataType::kDouble, std::monostate{}}};
  Metric null = scalar("catenary/1/f1_hz", DataType::kDouble, std::monostate{});
  Payload p;
  p.metrics = {m, null};
  const Payload back = round_trip(p);
  ASSERT_EQ(back.metrics.size(), 2u);
  const Metric& a = back.metrics[0];
  EXPECT_EQ(a.alias, 42u);
  EXPECT_EQ(a.timestamp_ms, 1765650000999u);
  EXPECT_TRUE(a.is_historical);
  EXPECT_EQ(a.properties, m.properties);
  ASSERT_NE(a.property("engUnit"), nullptr);
  EXPECT_EQ(std::get<std::string>(a.property("engUnit")->value), "N");
  EXPECT_TRUE(back.metrics[1].is_null());
  EXPECT_EQ(back.metrics[1].datatype, DataType::kDouble);
  EXPECT_FALSE(back.timestamp_ms);
  EXPECT_FALSE(back.seq);  // NDEATH, NCMD and DCMD carry none
}

// The byte sequences of the specification's "Array Types" examples (Sparkplug 3.0.0). Its
// Int8Array example gives 0xEF for -23, which is -17: two's complement of -23 is 0xE9.
TEST(Payload, ArraysArePackedAsTheSpecificationsExamples) {
  std::string e;
  EXPECT_EQ(pack_array(std::vector<std::int64_t>{-23, 123}, DataType::kInt8Array, &e), hex({0xE9, 0x7B}));
  EXPECT_EQ(pack_array(std::vector<std::int64_t>{-30000, 30000}, DataType::kInt16Array, &e),
            hex({0xD0, 0x8A, 0x30, 0x75}));
  EXPECT_EQ(pack_array(std::vector<std::int64_t>{-1, 315338746}, DataType::kInt32Array, &e),
            hex({0xFF, 0xFF, 0xFF, 0xFF, 0xFA, 0xAF, 0xCB, 0x12}));
  EXPECT_EQ(pack_array(std::vector<std::int64_t>{-4270929666821191986, -3601064768563266876}, DataType::kInt64Array, &e),
            hex({0xCE, 0x06, 0x72, 0xAC, 0x18, 0x9C, 0xBA, 0xC4, 0xC4, 0xBA, 0x9C, 0x18, 0xAC, 0x72, 0x06, 0xCE}));
  EXPECT_EQ(pack_array(std::vector<std::uint64_t>{23, 250}, DataType::kUInt8Array, &e), hex({0x17, 0xFA}));
  EXPECT_EQ(pack_array(std::vector<std::uint64_t>{30, 52360}, DataType::kUInt16Array, &e),
            hex({0x1E, 0x00, 0x88, 0xCC}));
  EXPECT_EQ(pack_array(std::vector<std::uint64_t>{52, 3293969225u}, DataType::kUInt32Array, &e),
            hex({0x34, 0x00, 0x00, 0x00, 0x49, 0xFB, 0x55, 0xC4}));
  EXPECT_EQ(pack_array(std::vector<std::uint64_t>{52, 16444743074749521625u}, DataType::kUInt64Array, &e),
            hex({0x34, 0, 0, 0, 0, 0, 0, 0, 0xD9, 0x9E, 0x02, 0xD1, 0xB2, 0x76, 0x37, 0xE4}));
  // The 'do not care' bits after the 12th are written as 0.
  EXPECT_EQ(pack_array(std::vector<bool>{false, false, true, true, false, true, false, false, true, true, false, true},
                       DataType::kBooleanArray, &e),
            hex({0x0C, 0x00, 0x00, 0x00, 0x34, 0xD0}));
  EXPECT_EQ(pack_array(std::vector<std::string>{"ABC", "hello"}, DataType::kStringArray, &e),
            hex({0x41, 0x42, 0x43, 0x00, 0x68, 0x65, 0x6c, 0x6c, 0x6f, 0x00}));
  EXPECT_TRUE(e.empty()) << e;
}

// The specification's FloatArray and DoubleArray examples list each element's bytes most
// significant first although its text says little endian (as every other example is); the
// text is what Tahu and sparkplug-payload users exchange, so each element here is the
// example's bytes reversed.
TEST(Payload, FloatingPointArraysAreLittleEndianAsTheTextSays) {
  std::string e;
  EXPECT_EQ(pack_array(std::vector<float>{1.23f, 89.341f}, DataType::kFloatArray, &e),
            hex({0xA4, 0x70, 0x9D, 0x3F, 0x98, 0xAE, 0xB2, 0x42}));
  EXPECT_EQ(pack_array(std::vector<double>{12.354213, 1022.9123213}, DataType::kDoubleArray, &e),
            hex({0xD7, 0xA2, 0x05, 0x68, 0x5B, 0xB5, 0x28, 0x40, 0x8E, 0x17, 0x1C, 0x6F, 0x4C, 0xF7, 0x8F, 0x40}));
}

TEST(Payload, ArraysOfEveryTypeRoundTripExactly) {
  Payload p;
  p.metrics = {
      scalar("i8", DataType::kInt8Array, std::vector<std::int64_t>{-128, 0, 127}),
      scalar("i16", DataType::kInt16Array, std::vector<std::int64_t>{-32768, 32767}),
      scalar("i32", DataType::kInt32Array, std::vector<std::int64_t>{-2147483648LL, 2147483647}),
      scalar("i64", DataType::kInt64Array, std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(), 1}),
      scalar("u8", DataType::kUInt8Array, std::vector<std::uint64_t>{0, 255}),
      scalar("u16", DataType::kUInt16Array, std::vector<std::uint64_t>{65535}),
      scalar("u32", DataType::kUInt32Array, std::vector<std::uint64_t>{4294967295u}),
      scalar("u64", DataType::kUInt64Array, std::vector<std::uint64_t>{std::numeric_limits<std::uint64_t>::max()}),
      scalar("f", DataType::kFloatArray, std::vector<float>{-0.5f, 3.0e38f, 1e-45f}),
      scalar("d", DataType::kDoubleArray, std::vector<double>{0.1, -1e308, 4.9e-324}),
      scalar("b", DataType::kBooleanArray, std::vector<bool>{true, false, true, true, true, true, true, true, false}),
      scalar("s", DataType::kStringArray, std::vector<std::string>{"", "a/b", "\xc3\xa9"}),
      scalar("t", DataType::kDateTimeArray, std::vector<std::uint64_t>{1256102875335, 1656107875000}),
      scalar("empty", DataType::kDoubleArray, std::vector<double>{}),
  };
  const Payload back = round_trip(p);
  ASSERT_EQ(back.metrics.size(), p.metrics.size());
  for (size_t i = 0; i < p.metrics.size(); ++i) EXPECT_EQ(back.metrics[i].value, p.metrics[i].value) << *p.metrics[i].name;
}

TEST(Payload, AValueThatDoesNotFitItsTypeIsNotEncoded) {
  std::string error;
  Payload p;
  p.metrics = {scalar("x", DataType::kInt8, std::int64_t{300})};
  EXPECT_TRUE(encode_payload(p, &error).empty());
  EXPECT_EQ(error, "metric 0 (\"x\"): 300 is outside the range of Int8");
  p.metrics = {scalar("y", DataType::kDouble, std::string("12"))};
  EXPECT_TRUE(encode_payload(p, &error).empty());
  EXPECT_EQ(error, "metric 0 (\"y\"): a Double cannot hold a string value");
}

TEST(Payload, BytesThatAreNoProtobufAreRejected) {
  std::string error;
  EXPECT_FALSE(decode_payload("\xff\xff\xff\xff", &error));
  EXPECT_EQ(error, "not a Sparkplug B payload (the 4 bytes are no valid protobuf message)");
  // A valid payload cut in the middle of a metric.
  Payload p;
  p.metrics = {scalar("rope/1/tension_n", DataType::kDouble, 1.0)};
  const std::string bytes = encode_payload(p);
  EXPECT_FALSE(decode_payload(std::string_view(bytes).substr(0, bytes.size() - 3), &error));
  EXPECT_NE(error.find("no valid protobuf message"), std::string::npos);
}

TEST(Payload, AnUnknownDatatypeIsNamedWithItsMetric) {
  std::string error;
  const std::string bytes = metric_field(field_bytes(1, "m") + field_varint(4, 99) + field_varint(10, 1));
  EXPECT_FALSE(decode_payload(bytes, &error));
  EXPECT_EQ(error, "metric 0 (\"m\"): unknown datatype 99 (known: 0..34)");
}

TEST(Payload, AValueFieldThatDoesNotFitTheDatatypeIsRejected) {
  std::string error;
  // Double declared, string_value sent.
  EXPECT_FALSE(decode_payload(metric_field(field_bytes(1, "a") + field_varint(4, 10) + field_bytes(15, "12")), &error));
  EXPECT_EQ(error, "metric 0 (\"a\"): a Double cannot hold a string value");
  // DoubleArray of 7 bytes.
  EXPECT_FALSE(decode_payload(metric_field(field_bytes(1, "b") + field_varint(4, 31) + field_bytes(16, "1234567")), &error));
  EXPECT_EQ(error, "metric 0 (\"b\"): DoubleArray of 7 bytes: not a multiple of 8");
  // Int8 with an int_value that is no 8-bit value.
  EXPECT_FALSE(decode_payload(metric_field(field_varint(4, 1) + field_varint(10, 300)), &error));
  EXPECT_EQ(error, "metric 0: 300 is outside the range of Int8");
  // PropertySet as a metric's type.
  EXPECT_FALSE(decode_payload(metric_field(field_varint(4, 20) + field_varint(10, 1)), &error));
  EXPECT_EQ(error, "metric 0: data type 20 is not a metric data type");
}

TEST(Payload, APropertySetWithMoreKeysThanValuesIsRejected) {
  std::string error;
  const std::string set = field_bytes(1, "engUnit") + field_bytes(1, "dt_s") +
                          field_bytes(2, field_varint(1, 12) + field_bytes(8, "mm"));
  EXPECT_FALSE(decode_payload(metric_field(field_bytes(1, "a") + field_varint(4, 10) + field_bytes(9, set)), &error));
  EXPECT_EQ(error, "metric 0 (\"a\"): PropertySet with 2 keys but 1 values");
}

// DATA messages need not carry a data type: the value stays as sent until the birth's type
// is applied.
TEST(Payload, AMetricWithoutDatatypeKeepsItsWireValueUntilResolved) {
  std::string error;
  // int_value 0xFFFFFFE9 (two's complement of -23), long_value, bytes.
  auto p = decode_payload(metric_field(field_varint(2, 7) + field_varint(10, 0xFFFFFFE9u)) +
                              metric_field(field_varint(2, 8) + field_bytes(16, std::string("\x00\x00\x00\x00\x00\x00\xf0\x3f", 8))),
                          &error);
  ASSERT_TRUE(p) << error;
  ASSERT_EQ(p->metrics.size(), 2u);
  EXPECT_EQ(p->metrics[0].datatype, DataType::kUnknown);
  EXPECT_FALSE(p->metrics[0].send_datatype);
  EXPECT_EQ(p->metrics[0].value, Value(std::uint64_t{0xFFFFFFE9u}));
  EXPECT_EQ(resolve(p->metrics[0].value, DataType::kInt8, &error), Value(std::int64_t{-23}));
  EXPECT_EQ(resolve(p->metrics[0].value, DataType::kInt32, &error), Value(std::int64_t{-23}));
  EXPECT_EQ(resolve(p->metrics[1].value, DataType::kDoubleArray, &error), Value(std::vector<double>{1.0}));
  EXPECT_FALSE(resolve(p->metrics[1].value, DataType::kBoolean, &error));
  EXPECT_EQ(error, "a Boolean cannot hold a bytes value");
  // UInt32 in long_value, as sparkplug-payload writes it, is read too.
  auto q = decode_payload(metric_field(field_varint(4, 7) + field_varint(11, 4000000000u)), &error);
  ASSERT_TRUE(q) << error;
  EXPECT_EQ(q->metrics[0].value, Value(std::uint64_t{4000000000u}));
}

TEST(Payload, NumbersGivesTheSamplesOfScalarsAndNumericArrays) {
  EXPECT_EQ(numbers(Value(2.5)), (std::vector<double>{2.5}));
  EXPECT_EQ(numbers(Value(std::vector<float>{0.5f, -1.0f})), (std::vector<double>{0.5, -1.0}));
  EXPECT_EQ(numbers(Value(std::int64_t{-3})), (std::vector<double>{-3}));
  EXPECT_EQ(numbers(Value(true)), (std::vector<double>{1}));
  EXPECT_FALSE(numbers(Value(std::string("1"))));
  EXPECT_FALSE(numbers(Value(std::monostate{})));
}

TEST(Payload, DatatypeNamesAreTheSpecificationsNames) {
  EXPECT_STREQ(datatype_name(DataType::kDoubleArray), "DoubleArray");
  EXPECT_STREQ(datatype_name(DataType::kUInt64), "UInt64");
  EXPECT_STREQ(datatype_name(static_cast<DataType>(77)), "Unknown");
  EXPECT_TRUE(is_array(DataType::kFloatArray));
  EXPECT_FALSE(is_array(DataType::kDouble));
}

}  // namespace
}  // namespace catenary::sparkplug
