#include "catenary/wire/payload_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "catenary/wire/payload_decoder.h"

namespace catenary::wire {
namespace {

using namespace catenary::ingest;

TEST(PayloadEncoder, BlockIsWrittenWithFixedFormatting) {
  SampleBlock b{1765650000.0, 0.002, {0.12, std::nullopt, -0.02}, 1234};
  EXPECT_EQ(encode_payload(b).value(),
            "{\"t0\": 1765650000.000000, \"dt\": 0.002, \"v\": [0.120000, null, -0.020000], \"seq\": 1234}");
}

TEST(PayloadEncoder, SingleSampleUsesTheTForm) {
  SampleBlock b{1765650000.25, 0, {19200.0}, std::nullopt};
  EXPECT_EQ(encode_payload(b).value(), "{\"t\": 1765650000.250000, \"v\": 19200.000000}");
}

TEST(PayloadEncoder, NonFiniteValuesBecomeNull) {
  SampleBlock b{1765650000.0, 0.1, {std::numeric_limits<double>::quiet_NaN(), INFINITY}, std::nullopt};
  EXPECT_EQ(encode_payload(b).value(), "{\"t0\": 1765650000.000000, \"dt\": 0.1, \"v\": [null, null]}");
}

TEST(PayloadEncoder, UndecodableBlocksAreRefused) {
  EXPECT_FALSE(encode_payload(SampleBlock{1765650000.0, 0.1, {}, std::nullopt}));
  EXPECT_FALSE(encode_payload(SampleBlock{NAN, 0.1, {1.0}, std::nullopt}));
  EXPECT_FALSE(encode_payload(SampleBlock{1765650000.0, 0, {1.0, 2.0}, std::nullopt}));
  EXPECT_FALSE(encode_payload(SampleBlock{1765650000.0, -1, {1.0}, std::nullopt}));
}

TEST(PayloadEncoder, RoundTripThroughTheDecoderKeepsEverySampleToTheMicroUnit) {
  SampleBlock b{1765650123.456789, 0.002, {}, 42};
  for (int i = 0; i < 50; ++i) b.values.push_back(i == 7 ? std::optional<double>{} : std::sin(i) * 7.75);
  const auto payload = encode_payload(b).value();
  const auto d = decode_payload(payload);
  ASSERT_TRUE(d.ok()) << d.detail;
  EXPECT_NEAR(d.block->t0_s, b.t0_s, 1e-6);
  EXPECT_DOUBLE_EQ(d.block->dt_s, b.dt_s);
  EXPECT_EQ(d.block->seq, b.seq);
  ASSERT_EQ(d.block->values.size(), b.values.size());
  for (size_t i = 0; i < b.values.size(); ++i) {
    ASSERT_EQ(d.block->values[i].has_value(), b.values[i].has_value()) << i;
    if (b.values[i]) {
      EXPECT_NEAR(*d.block->values[i], *b.values[i], 5e-7) << i;
    }
  }
  EXPECT_EQ(encode_payload(*d.block).value(), payload);  // the re-encoding is byte-identical
}

}  // namespace
}  // namespace catenary::wire
