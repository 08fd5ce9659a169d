#include "catenary/alarm/alarm_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace catenary::alarm {
namespace {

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

TEST(AlarmJson, StatePayloadHasTheContractFieldsWithTheirTypes) {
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

TEST(AlarmJson, NormalStateHasSeverityNoneAndNullSince) {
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

TEST(AlarmJson, TransitionPayloadCarriesItsId) {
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
}

TEST(AlarmJson, InvalidUtf8AndNonFiniteNumbersNeverThrow) {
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

TEST(AlarmJson, SnapshotRoundTrips) {
  AlarmEngine e = active_collision_engine();
  ASSERT_TRUE(e.shelve(collision_id(3), kT0 + 60, kT0 + 1, "op").ok);
  const EngineSnapshot before = e.snapshot();
  json::Problems problems;
  const auto after = read_snapshot(snapshot_json(before), problems);
  ASSERT_TRUE(after) << problems.text();
  EXPECT_EQ(after->next_event_id, before.next_event_id);
  ASSERT_EQ(after->alarms.size(), 1u);
  const AlarmRecord& a = after->alarms[0];
  const AlarmRecord& b = before.alarms[0];
  EXPECT_EQ(a.state.id, b.state.id);
  EXPECT_EQ(a.state.isa, IsaState::kShelved);
  EXPECT_EQ(a.state.shelved_until_s, b.state.shelved_until_s);
  EXPECT_EQ(a.state.shelved_by, "op");
  EXPECT_EQ(a.state.value, b.state.value);
  EXPECT_EQ(a.state.last_event_id, b.state.last_event_id);
  EXPECT_EQ(a.tracker.debounced, Severity::kAlarm);
  EXPECT_EQ(a.tracker.active_since_s, b.tracker.active_since_s);
  EXPECT_EQ(a.tracker.last_t_s, b.tracker.last_t_s);
}

TEST(AlarmJson, SnapshotProblemsNameTheKeyPath) {
  AlarmEngine e = active_collision_engine();
  nlohmann::json j = snapshot_json(e.snapshot());
  j["alarms"][0]["state"]["shelved"] = "no";
  j["alarms"][0]["tracker"]["debounced"] = "severe";
  j["next_event_id"] = -3;
  json::Problems problems;
  EXPECT_FALSE(read_snapshot(j, problems));
  const std::string text = problems.text();
  EXPECT_NE(text.find("/alarms/0/state/shelved: expected true or false"), std::string::npos) << text;
  EXPECT_NE(text.find("/alarms/0/tracker/debounced: expected one of"), std::string::npos) << text;
  EXPECT_NE(text.find("/next_event_id: expected an integer >= 0, found -3"), std::string::npos) << text;
  EXPECT_FALSE(read_snapshot(nlohmann::json(7), problems));  // no throw on a non-object
}

}  // namespace
}  // namespace catenary::alarm
