#include "catenary/wire/origin.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace catenary::wire {
namespace {

const Origin kOrigin{"0123456789abcdef0123456789abcdef", 7};

TEST(Origin, AddsInstallationIdAndRunAndKeepsEveryMember) {
  const std::string payload = R"({"id": 12, "value": 0.1, "message": "a \"quoted\" }"})";
  const auto j = nlohmann::json::parse(with_origin(payload, kOrigin));
  EXPECT_EQ(j.at("installation_id"), kOrigin.installation_id);
  EXPECT_EQ(j.at("run"), 7u);
  EXPECT_EQ(j.at("id"), 12);
  EXPECT_EQ(j.at("value"), 0.1);
  EXPECT_EQ(j.at("message"), "a \"quoted\" }");
  EXPECT_EQ(j.size(), 5u);
  // The original text is a prefix: nothing was reformatted.
  EXPECT_EQ(with_origin(payload, kOrigin).rfind(payload.substr(0, payload.size() - 1), 0), 0u);
}

TEST(Origin, AnEmptyObjectGetsNoLeadingComma) {
  const auto j = nlohmann::json::parse(with_origin("{}", kOrigin));
  EXPECT_EQ(j.size(), 2u);
  EXPECT_EQ(j.at("run"), 7u);
}

TEST(Origin, LeavesAClearAndAnEmptyOriginAlone) {
  EXPECT_EQ(with_origin("", kOrigin), "");  // an empty retained payload clears the topic
  EXPECT_EQ(with_origin("[1]", kOrigin), "[1]");
  EXPECT_EQ(with_origin(R"({"a": 1})", Origin{}), R"({"a": 1})");
}

TEST(Origin, OnlyTheKindsThatRecordSomethingCarryIt) {
  for (Kind k : {Kind::kAlarmEvent, Kind::kAlarmState, Kind::kReply, Kind::kTrip}) {
    OutMessage m{k, "event/x", "{\"a\": 1}", std::nullopt};
    stamp_origin(m, kOrigin);
    EXPECT_EQ(nlohmann::json::parse(m.payload).at("run"), 7u) << kind_name(k);
  }
  for (Kind k : {Kind::kStatus, Kind::kEstimate, Kind::kPrediction}) {
    OutMessage m{k, "estimate/x", "{\"a\": 1}", std::nullopt};
    stamp_origin(m, kOrigin);
    EXPECT_EQ(m.payload, "{\"a\": 1}") << kind_name(k);
  }
}

}  // namespace
}  // namespace catenary::wire
