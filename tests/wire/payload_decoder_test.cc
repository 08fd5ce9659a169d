#include "catenary/wire/payload_decoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace catenary::wire {

using namespace catenary::ingest;
namespace {

TEST(PayloadDecoder, TheContractExampleDecodesToExactValues) {
  const DecodedPayload d = decode_payload(R"({"t0": 1765650000.000, "dt": 0.002, "v": [0.12, 0.15, -0.02], "seq": 1234})");
  ASSERT_TRUE(d.ok()) << d.detail;
  EXPECT_EQ(d.block->t0_s, 1765650000.0);
  EXPECT_EQ(d.block->dt_s, 0.002);
  ASSERT_EQ(d.block->values.size(), 3u);
  EXPECT_EQ(*d.block->values[0], 0.12);
  EXPECT_EQ(*d.block->values[1], 0.15);
  EXPECT_EQ(*d.block->values[2], -0.02);
  EXPECT_EQ(*d.block->seq, 1234u);
  EXPECT_EQ(d.unknown_fields, 0u);
}

TEST(PayloadDecoder, NullIsAMissingSampleNeverAValue) {
  const DecodedPayload d = decode_payload(R"({"t0": 1765650000.5, "dt": 0.01, "v": [1, null, -2.5e-3, null]})");
  ASSERT_TRUE(d.ok()) << d.detail;
  ASSERT_EQ(d.block->values.size(), 4u);
  EXPECT_EQ(*d.block->values[0], 1.0);
  EXPECT_FALSE(d.block->values[1].has_value());
  EXPECT_EQ(*d.block->values[2], -0.0025);
  EXPECT_FALSE(d.block->values[3].has_value());
  EXPECT_FALSE(d.block->seq.has_value());
}

TEST(PayloadDecoder, OneSampleFormsDecode) {
  const DecodedPayload t = decode_payload(R"({"t": 1765650000.25, "v": 19200})");
  ASSERT_TRUE(t.ok()) << t.detail;
  EXPECT_EQ(t.block->t0_s, 1765650000.25);
  EXPECT_EQ(t.block->dt_s, 0.0);
  ASSERT_EQ(t.block->values.size(), 1u);
  EXPECT_EQ(*t.block->values[0], 19200.0);

  const DecodedPayload missing = decode_payload(R"({"t": 1765650000.25, "v": null})");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(missing.block->values[0].has_value());

  const DecodedPayload no_dt = decode_payload(R"({"t0": 1765650000.25, "v": [6.44], "seq": 0})");
  ASSERT_TRUE(no_dt.ok()) << no_dt.detail;
  EXPECT_EQ(no_dt.block->dt_s, 0.0);
  EXPECT_EQ(*no_dt.block->seq, 0u);
}

TEST(PayloadDecoder, UnknownKeysAreIgnoredAndCounted) {
  const DecodedPayload d = decode_payload(
      R"({"unit": "mm", "t0": 1765650000.0, "dt": 0.5, "v": [2], "gateway": {"fw": [1, 2]}})");
  ASSERT_TRUE(d.ok()) << d.detail;
  EXPECT_EQ(d.unknown_fields, 2u);
  EXPECT_EQ(*d.block->values[0], 2.0);
}

TEST(PayloadDecoder, NestingUpToTheCapIsAccepted) {
  const std::string eight_deep = R"({"t": 1765650000.0, "v": 1, "x": )" + std::string(7, '[') + std::string(7, ']') + "}";
  EXPECT_TRUE(decode_payload(eight_deep).ok());
  const std::string nine_deep = R"({"t": 1765650000.0, "v": 1, "x": )" + std::string(8, '[') + std::string(8, ']') + "}";
  EXPECT_EQ(decode_payload(nine_deep).reason, Rejection::kTooDeep);
  // Brackets inside strings are not nesting.
  EXPECT_TRUE(decode_payload(R"({"t": 1765650000.0, "v": 1, "x": "[[[[[[[[[[{{{{{{\"]"})").ok());
}

TEST(PayloadDecoder, A100000DeepPayloadIsRefusedWithoutRecursion) {
  DecodeOptions o;
  o.max_payload_bytes = 1u << 20;  // let it past the size cap
  EXPECT_EQ(decode_payload(std::string(100000, '['), o).reason, Rejection::kTooDeep);
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
  EXPECT_EQ(decode_payload(objects, o).reason, Rejection::kTooDeep);
}

TEST(PayloadDecoder, TheSizeCapIsCheckedBeforeParsing) {
  DecodeOptions o;
  o.max_payload_bytes = 40;
  const std::string p = R"({"t": 1765650000.0, "v": 1})";
  EXPECT_TRUE(decode_payload(p, o).ok());
  EXPECT_EQ(decode_payload(p + std::string(20, ' '), o).reason, Rejection::kPayloadTooLarge);
}

TEST(PayloadDecoder, TheLargestLegitimateBlockIsAccepted) {
  // 1 s at 1 kHz with six significant digits: about 10 KB.
  std::string v;
  char sample[32];
  for (int i = 0; i < 1000; ++i) {
    std::snprintf(sample, sizeof sample, "%s%.6f", i ? "," : "", 0.001 * i - 0.5);
    v.append(sample);
  }
  const std::string p = R"({"t0": 1765650000.0, "dt": 0.001, "v": [)" + v + "], \"seq\": 18446744073709551615}";
  const DecodedPayload d = decode_payload(p);
  ASSERT_TRUE(d.ok()) << d.detail;
  EXPECT_EQ(d.block->values.size(), 1000u);
  EXPECT_EQ(*d.block->seq, 18446744073709551615u);
}

TEST(PayloadDecoder, RefusalsNameTheField) {
  EXPECT_EQ(decode_payload(R"({"t0": 1765650000.0, "dt": 0.002, "v": [0.12, "NaN"]})").detail,
            "v[1]: expected a number or null, found \"NaN\" (non-finite numbers are refused)");
  EXPECT_EQ(decode_payload("7").detail, "expected an object, found 7");
  EXPECT_EQ(decode_payload(R"({"t0": 1765650000.0, "dt": 0, "v": [1, 2]})").detail,
            "dt: 0 s, expected > 0 and <= 60");
}

// Mutated and random inputs: never an exception, and anything accepted holds only finite
// values and times in range.
TEST(PayloadDecoder, MutatedPayloadsNeverThrowOrYieldNonFiniteValues) {
  std::mt19937 rng(20251213);
  const std::string base = R"({"t0": 1765650000.000, "dt": 0.002, "v": [0.12, null, -0.02], "seq": 1234})";
  const std::string alphabet = "{}[]\",:0123456789.eE+-nultrfaNI \\\x80\xff";
  size_t accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string p = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % (p.size() + 1);
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: p.insert(p.begin() + static_cast<std::ptrdiff_t>(at), c); break;
        case 1: if (at < p.size()) p[at] = c; break;
        default: if (at < p.size()) p.erase(at, 1); break;
      }
    }
    DecodedPayload d;
    EXPECT_NO_THROW(d = decode_payload(p));
    if (!d.ok()) continue;
    ++accepted;
    EXPECT_TRUE(std::isfinite(d.block->t0_s) && d.block->t0_s >= 946684800.0) << p;
    EXPECT_TRUE(d.block->values.size() == 1 || d.block->dt_s > 0) << p;
    for (const auto& v : d.block->values) EXPECT_TRUE(!v || std::isfinite(*v)) << p;
  }
  EXPECT_GT(accepted, 0u);
}

}  // namespace
}  // namespace catenary::wire
