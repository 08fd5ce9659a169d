// Moving every time an alarm carries by one offset (the daemon's wall-clock steps): an engine
// restored from a moved snapshot and driven at moved times does exactly what the original
// does, moved; the durations (delays, shelves) are untouched.
#include "catenary/alarm/time_shift.h"

#include <gtest/gtest.h>

#include <vector>

#include "engine_support.h"

namespace catenary::alarm {
namespace {

using testing::kSteady;
using testing::kT0;

constexpr double kOnDelayS = 10, kOffDelayS = 15, kShelveS = 300;

AlarmRule delayed_rule() {
  return boolean_rule(daemon_id("commands"), Severity::kAlarm, "commands", kOnDelayS, kOffDelayS);
}

// Raised (on-delay passed), condition gone, half of the off-delay run, a shelf set: every
// time an alarm keeps is in use.
AlarmEngine midway() {
  AlarmEngine e = testing::engine_with(delayed_rule());
  const AlarmId id = daemon_id("commands");
  e.update(id, 1, kT0, kSteady);
  e.tick(kT0 + kOnDelayS + 1);
  e.update(id, 0, kT0 + 20, kSteady);
  EXPECT_TRUE(e.shelve(id, kT0 + 25 + kShelveS, kT0 + 25, "shift-lead").ok);
  e.tick(kT0 + 26);
  return e;
}

TEST(TimeShift, AMovedEngineDoesTheSameMoved) {
  for (const double offset : {3600.0, -3600.0}) {
    SCOPED_TRACE(offset);
    AlarmEngine original = midway();
    AlarmEngine moved = testing::engine_with(delayed_rule());
    EXPECT_TRUE(moved.restore(shifted(original.snapshot(), offset)).empty());
    const AlarmId id = daemon_id("commands");
    for (const double t : {kT0 + 30, kT0 + 100, kT0 + 25 + kShelveS + 0.5, kT0 + 400}) {
      const std::vector<AlarmTransition> a = original.tick(t);
      const std::vector<AlarmTransition> b = moved.tick(t + offset);
      ASSERT_EQ(a.size(), b.size()) << t - kT0;
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].to, b[i].to);
        EXPECT_EQ(a[i].cause, b[i].cause);
        EXPECT_DOUBLE_EQ(b[i].t_s, a[i].t_s + offset);
        EXPECT_EQ(shifted(a[i], offset).decided_t_s, b[i].decided_t_s);
      }
    }
    // The shelf ended kShelveS after it began, in both.
    EXPECT_FALSE(original.state(id).shelved);
    EXPECT_DOUBLE_EQ(*moved.state(id).last_change_s, *original.state(id).last_change_s + offset);
  }
}

TEST(TimeShift, EveryTimeMovesAndNothingElse) {
  const EngineSnapshot s = midway().snapshot();
  const EngineSnapshot m = shifted(s, 60);
  ASSERT_EQ(s.alarms.size(), 1u);
  const AlarmRecord& a = s.alarms[0];
  const AlarmRecord& b = m.alarms[0];
  auto moved = [](std::optional<double> x, std::optional<double> y) { return x.has_value() == y.has_value() && (!x || *y == *x + 60); };
  EXPECT_TRUE(a.state.shelved_until_s && moved(a.state.shelved_until_s, b.state.shelved_until_s));
  EXPECT_TRUE(moved(a.state.since_s, b.state.since_s));
  EXPECT_TRUE(a.state.updated_s && moved(a.state.updated_s, b.state.updated_s));
  EXPECT_TRUE(moved(a.state.last_change_s, b.state.last_change_s));
  EXPECT_TRUE(a.tracker.pending_since_s && moved(a.tracker.pending_since_s, b.tracker.pending_since_s));
  EXPECT_TRUE(moved(a.tracker.active_since_s, b.tracker.active_since_s));
  EXPECT_TRUE(moved(a.tracker.last_t_s, b.tracker.last_t_s));
  EXPECT_TRUE(moved(a.tracker.level_since_s, b.tracker.level_since_s));
  EXPECT_EQ(b.state.isa, a.state.isa);
  EXPECT_EQ(m.next_event_id, s.next_event_id);
  EXPECT_EQ(latest_time_s(m), *latest_time_s(s) + 60);
  EXPECT_FALSE(latest_time_s(EngineSnapshot{}));
}

}  // namespace
}  // namespace catenary::alarm
