#include "catenary/alarm/state_file_json.h"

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

TEST(StateFileJson, SnapshotRoundTrips) {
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

TEST(StateFileJson, SnapshotProblemsNameTheKeyPath) {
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
