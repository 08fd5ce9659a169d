// Every file in tests/data/bad_payloads/ is refused with the reason its name begins with.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "catenary/wire/payload_decoder.h"

namespace catenary::wire {

using namespace catenary::ingest;
namespace {

const std::filesystem::path kCorpus = std::filesystem::path(CATENARY_SOURCE_DIR) / "tests/data/bad_payloads";

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<Rejection> rejection_named(const std::string& name) {
  for (size_t i = 0; i < kRejectionCount; ++i) {
    const auto r = static_cast<Rejection>(i);
    if (name == rejection_name(r)) return r;
  }
  return std::nullopt;
}

TEST(BadPayloads, EveryFileIsRefusedWithTheReasonInItsName) {
  size_t files = 0;
  std::set<std::string> reasons_seen;
  for (const auto& entry : std::filesystem::directory_iterator(kCorpus)) {
    if (entry.path().extension() != ".json") continue;
    const std::string stem = entry.path().stem().string();
    const auto dash = stem.find("--");
    ASSERT_NE(dash, std::string::npos) << stem << ": name must be <reason>--<what>";
    const auto expected = rejection_named(stem.substr(0, dash));
    ASSERT_TRUE(expected) << stem << ": no rejection named " << stem.substr(0, dash);
    const DecodedPayload d = decode_payload(read_bytes(entry.path()));
    EXPECT_FALSE(d.ok()) << stem;
    EXPECT_FALSE(d.block.has_value()) << stem;  // nothing becomes a value
    EXPECT_EQ(rejection_name(d.reason), stem.substr(0, dash)) << stem << ": " << d.detail;
    EXPECT_FALSE(d.detail.empty()) << stem;
    reasons_seen.insert(stem.substr(0, dash));
    ++files;
  }
  EXPECT_GE(files, 60u);
  // Every decoder reason but the internal one has at least one case.
  for (Rejection r : {Rejection::kPayloadTooLarge, Rejection::kEmpty, Rejection::kInvalidUtf8, Rejection::kTooDeep,
                      Rejection::kNotJson, Rejection::kNotObject, Rejection::kMissingField, Rejection::kWrongType,
                      Rejection::kConflictingFields, Rejection::kNonFinite, Rejection::kNoSamples,
                      Rejection::kTooManySamples, Rejection::kBadDt, Rejection::kBadTime, Rejection::kBadSeq})
    EXPECT_TRUE(reasons_seen.count(rejection_name(r))) << rejection_name(r);
}

}  // namespace
}  // namespace catenary::wire
