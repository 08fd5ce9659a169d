#include "catenary/wire/alarm_payloads.h"

#include "catenary/alarm/alarm_engine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace catenary::wire {
namespace {

using namespace catenary::alarm;

constexpr double kT0 = 1765650000.0;

AlarmEngine active_collision_engine() {
  AlarmRule r;
  r.id = collision_id(3);
  r.description = "catenaries 3# and 4#";
  r.unit = "mm";
  r.alarm = 350;
  AlarmEngine e({r});
  e.update(r.id, 366, kT0, {OperatingState::kSteady});
  return e;
}

TEST(AlarmPayloads, StatePayloadHasTheContractFieldsWithTheirTypes) {
  const AlarmEngine e = active_collision_engine();
  const auto j = nlohmann::json::parse(state_payload(e.state(collision_id(3))));
  ASSERT_TRUE(j.is_object());
  for (const char* key : {"active", "acked", "severity", "value", "limit", "unit", "since",
                          "message", "state", "shelved", "suppressed", "event_id", "type",
                          "subject"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["active"].is_boolean());
  EXPECT_EQ(j["active"], true);
  EXPECT_EQ(j["acked"], false);
  EXPECT_EQ(j["severity"], "alarm");
  EXPECT_TRUE(j["value"].is_number());
  EXPECT_EQ(j["value"], 366.0);
  EXPECT_EQ(j["limit"], 350.0);
  EXPECT_EQ(j["unit"], "mm");
  EXPECT_TRUE(j["since"].is_number());
  EXPECT_DOUBLE_EQ(j["since"].get<double>(), kT0);
  EXPECT_TRUE(j["message"].is_string());
  EXPECT_EQ(j["state"], "unack_active");
  EXPECT_EQ(j["shelved"], false);
  EXPECT_EQ(j["suppressed"], false);
  EXPECT_TRUE(j["event_id"].is_number_unsigned());
  EXPECT_EQ(j["event_id"], 1u);
  EXPECT_EQ(j["type"], "collision");
  EXPECT_EQ(j["subject"], "catenary-3-4");
}

TEST(AlarmPayloads, NormalStateHasSeverityNoneAndNullSince) {
  AlarmRule r;
  r.id = drum_deflection_id();
  r.unit = "mm";
  r.warning = 2;
  const AlarmEngine e({r});
  const auto j = state_json(e.state(r.id));
  EXPECT_EQ(j["severity"], "none");
  EXPECT_TRUE(j["since"].is_null());
  EXPECT_TRUE(j["value"].is_null());
  EXPECT_EQ(j["limit"], 2.0);
  EXPECT_EQ(j["state"], "normal");
}

TEST(AlarmPayloads, TransitionPayloadCarriesItsId) {
  AlarmRule r;
  r.id = collision_id(3);
  r.unit = "mm";
  r.alarm = 350;
  AlarmEngine e({r});
  const auto out = e.update(r.id, 366, kT0, {OperatingState::kSteady});
  ASSERT_EQ(out.size(), 1u);
  const auto j = nlohmann::json::parse(transition_payload(out[0]));
  EXPECT_TRUE(j["id"].is_number_unsigned());
  EXPECT_EQ(j["id"], out[0].event_id);
  EXPECT_EQ(j["type"], "collision");
  EXPECT_EQ(j["subject"], "catenary-3-4");
  EXPECT_EQ(j["topic"], "alarm/collision/catenary-3-4");
  EXPECT_EQ(j["from"], "normal");
  EXPECT_EQ(j["to"], "unack_active");
  EXPECT_EQ(j["cause"], "condition");
  EXPECT_TRUE(j["by"].is_null());
  EXPECT_EQ(j["active"], true);
  EXPECT_EQ(j["severity"], "alarm");
  EXPECT_EQ(j["value"], 366.0);
  EXPECT_EQ(j["limit"], 350.0);
  EXPECT_EQ(j["unit"], "mm");
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), kT0);
  EXPECT_TRUE(j["message"].is_string());
  // What it did and how it was decided (no delay: the value that decided is the value now).
  EXPECT_EQ(j["what"], "raised");
  EXPECT_EQ(j["boolean"], false);
  EXPECT_EQ(j["reason"], "≥ 350 mm; now 366 mm");
  EXPECT_EQ(j["decided_value"], 366.0);
  EXPECT_DOUBLE_EQ(j["decided_t"].get<double>(), kT0);
  const auto state = state_json(e.state(r.id));
  EXPECT_EQ(state["reason"], j["reason"]);
  EXPECT_EQ(state["decided_value"], 366.0);
}

TEST(AlarmPayloads, ABooleanConditionSaysSo) {
  const AlarmRule r = boolean_rule(equalizer_id(2), Severity::kAlarm, "equilibrator cylinder 2#");
  AlarmEngine e({r});
  const auto out = e.update(r.id, 1, kT0, {OperatingState::kSteady});
  ASSERT_EQ(out.size(), 1u);
  const auto j = transition_json(out[0]);
  EXPECT_EQ(j["boolean"], true);
  EXPECT_EQ(j["reason"], "present");
  EXPECT_EQ(state_json(e.state(r.id))["boolean"], true);
  // Before any transition the state's reason is null, not "".
  AlarmRule other;
  other.id = drum_deflection_id();
  other.alarm = 2;
  const AlarmEngine fresh({other});
  EXPECT_TRUE(state_json(fresh.state(other.id))["reason"].is_null());
}

TEST(AlarmPayloads, InvalidUtf8AndNonFiniteNumbersNeverThrow) {
  AlarmState s;
  s.id = sensor_id("sheave-4-deflection");
  s.message = std::string("bad \xff\xfe bytes");
  s.value = std::numeric_limits<double>::quiet_NaN();
  s.limit = std::numeric_limits<double>::infinity();
  s.shelved_by = "\xc3";  // truncated sequence
  std::string text;
  ASSERT_NO_THROW(text = state_payload(s));
  const auto j = nlohmann::json::parse(text);  // valid UTF-8 JSON
  EXPECT_TRUE(j["value"].is_null());
  EXPECT_TRUE(j["limit"].is_null());
  EXPECT_EQ(j["message"], "bad \xef\xbf\xbd\xef\xbf\xbd bytes");
  EXPECT_EQ(text.find("NaN"), std::string::npos);

  AlarmTransition t;
  t.id = s.id;
  t.message = s.message;
  t.who = "\xff";
  t.t_s = std::numeric_limits<double>::infinity();
  ASSERT_NO_THROW(text = transition_payload(t));
  EXPECT_TRUE(nlohmann::json::parse(text)["t"].is_null());
}

}  // namespace
}  // namespace catenary::wire
