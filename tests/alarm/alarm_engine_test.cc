#include "catenary/alarm/alarm_engine.h"
#include "engine_support.h"

#include <gtest/gtest.h>

#include <cmath>

namespace catenary::alarm {
namespace {

using testing::engine_with;
using testing::kAccelerating;
using testing::kSteady;
using testing::kT0;

// Collision risk of catenaries 3# and 4#: summed midspan amplitudes against the 350 mm clear
// spacing. Delays are zero unless a test sets them.
AlarmRule collision_rule() {
  AlarmRule r;
  r.id = collision_id(3);
  r.description = "catenaries 3# and 4#";
  r.unit = "mm";
  r.warning = 280;
  r.alarm = 350;
  r.critical = 420;
  r.deadband = 10;
  return r;
}

// A rule that leaves the configuration: one last transition, active or not, to normal with
// the next event id and cause "removed"; the engine then has no such alarm, and a second
// removal gives nothing.
TEST(AlarmRemoval, AnActiveAlarmEndsWithOneRemovedTransitionAndIsGone) {
  AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  const auto raised = e.update(r.id, 400, kT0, kSteady);
  ASSERT_EQ(raised.size(), 1u);
  const auto gone = e.remove(r.id, kT0 + 5);
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->event_id, raised[0].event_id + 1);
  EXPECT_EQ(gone->from, IsaState::kUnackActive);
  EXPECT_EQ(gone->to, IsaState::kNormal);
  EXPECT_EQ(gone->from_severity, Severity::kAlarm);
  EXPECT_EQ(gone->severity, Severity::kNone);
  EXPECT_EQ(gone->cause, Cause::kRemoved);
  EXPECT_DOUBLE_EQ(gone->t_s, kT0 + 5);
  EXPECT_STREQ(transition_kind(gone->from, gone->to, gone->from_severity, gone->severity, gone->cause), "removed");
  EXPECT_FALSE(e.has(r.id));
  EXPECT_FALSE(e.remove(r.id, kT0 + 6));
  EXPECT_EQ(e.next_event_id(), gone->event_id + 1);
}

TEST(AlarmRemoval, ANormalAlarmToo) {
  AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  const auto gone = e.remove(r.id, kT0);
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->from, IsaState::kNormal);
  EXPECT_EQ(gone->to, IsaState::kNormal);
  EXPECT_EQ(gone->cause, Cause::kRemoved);
  EXPECT_FALSE(e.has(r.id));
}

// A saved state with an alarm this engine has no rule for (the state of a larger hoist):
// restore() drops it, remove_unconfigured() ends it with one removed transition from its
// saved state, with an id after every id of the snapshot; the alarms with rules are untouched.
TEST(AlarmRemoval, ASavedAlarmWithoutARuleEndsWithARemovedTransitionFromItsSavedState) {
  AlarmRule kept = collision_rule();
  AlarmRule gone_rule = collision_rule();
  gone_rule.id = collision_id(5);
  AlarmEngine larger = engine_with(gone_rule);
  ASSERT_EQ(larger.update(gone_rule.id, 400, kT0, kSteady).size(), 1u);  // saved active
  const EngineSnapshot saved = larger.snapshot();

  AlarmEngine e = engine_with(kept);
  ASSERT_EQ(e.restore(saved).size(), 1u);  // one note: no rule
  const auto gone = e.remove_unconfigured(saved, kT0 + 10);
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0].id, gone_rule.id);
  EXPECT_EQ(gone[0].from, IsaState::kUnackActive);
  EXPECT_EQ(gone[0].to, IsaState::kNormal);
  EXPECT_EQ(gone[0].from_severity, Severity::kAlarm);
  EXPECT_EQ(gone[0].cause, Cause::kRemoved);
  EXPECT_DOUBLE_EQ(gone[0].t_s, kT0 + 10);
  EXPECT_EQ(gone[0].event_id, saved.next_event_id);
  EXPECT_FALSE(e.has(gone_rule.id));
  EXPECT_TRUE(e.has(kept.id));
  EXPECT_EQ(e.next_event_id(), gone[0].event_id + 1);
  // Nothing more to remove once the state saved next is taken.
  EXPECT_TRUE(e.remove_unconfigured(e.snapshot(), kT0 + 11).empty());
}

TEST(AlarmOnDelay, ConditionHeldForLessThanTheDelayDoesNotActivate) {
  AlarmRule r = collision_rule();
  r.on_delay_s = 10;
  AlarmEngine e = engine_with(r);
  EXPECT_TRUE(e.update(r.id, 400, kT0, kSteady).empty());
  EXPECT_TRUE(e.update(r.id, 400, kT0 + 9, kSteady).empty());  // 0.9 x delay
  EXPECT_TRUE(e.tick(kT0 + 9.9).empty());
  EXPECT_FALSE(e.state(r.id).active);
  EXPECT_EQ(e.state(r.id).isa, IsaState::kNormal);
}

TEST(AlarmOnDelay, ActivatesAtTheDeadlineWhateverTheCallRate) {
  // Rule: the alarm becomes active at (start of the condition) + on_delay_s, the held value
  // being assumed until the next call; since and the transition time are that deadline.
  AlarmRule r = collision_rule();
  r.on_delay_s = 10;
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  const auto out = e.update(r.id, 401, kT0 + 12.5, kSteady);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].from, IsaState::kNormal);
  EXPECT_EQ(out[0].to, IsaState::kUnackActive);
  EXPECT_EQ(out[0].severity, Severity::kAlarm);
  EXPECT_EQ(out[0].cause, Cause::kCondition);
  EXPECT_DOUBLE_EQ(out[0].t_s, kT0 + 10);
  EXPECT_DOUBLE_EQ(*e.state(r.id).since_s, kT0 + 10);
  EXPECT_TRUE(e.state(r.id).active);
  EXPECT_FALSE(e.state(r.id).acked);
  EXPECT_EQ(e.state(r.id).limit, 350);
}

TEST(AlarmOnDelay, TickAloneActivatesAndAnInterruptionRestartsTheDelay) {
  AlarmRule r = collision_rule();
  r.on_delay_s = 10;
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  e.update(r.id, 100, kT0 + 5, kSteady);  // condition broken
  e.update(r.id, 400, kT0 + 6, kSteady);  // delay restarts here
  EXPECT_TRUE(e.tick(kT0 + 15.9).empty());
  const auto out = e.tick(kT0 + 30);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].t_s, kT0 + 16);
  EXPECT_DOUBLE_EQ(*e.state(r.id).since_s, kT0 + 16);
}

TEST(AlarmOffDelay, ReturnsToNormalOnlyAfterTheConditionStayedClear) {
  AlarmRule r = collision_rule();
  r.off_delay_s = 5;
  AlarmEngine e = engine_with(r);
  ASSERT_EQ(e.update(r.id, 400, kT0, kSteady).size(), 1u);
  EXPECT_TRUE(e.update(r.id, 100, kT0 + 1, kSteady).empty());
  EXPECT_TRUE(e.tick(kT0 + 5.5).empty());  // 0.9 x delay clear
  EXPECT_TRUE(e.state(r.id).active);
  const auto out = e.tick(kT0 + 7);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].from, IsaState::kUnackActive);
  EXPECT_EQ(out[0].to, IsaState::kRtnUnack);
  EXPECT_EQ(out[0].severity, Severity::kNone);
  EXPECT_DOUBLE_EQ(out[0].t_s, kT0 + 6);
  EXPECT_FALSE(e.state(r.id).active);
  EXPECT_DOUBLE_EQ(*e.state(r.id).since_s, kT0);  // kept while it awaits acknowledgement
}

TEST(AlarmOffDelay, AConditionReturningWithinTheDelayKeepsTheAlarmWithoutTransitions) {
  AlarmRule r = collision_rule();
  r.off_delay_s = 5;
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  EXPECT_TRUE(e.update(r.id, 100, kT0 + 1, kSteady).empty());
  EXPECT_TRUE(e.update(r.id, 400, kT0 + 4, kSteady).empty());
  EXPECT_TRUE(e.tick(kT0 + 100).empty());
  EXPECT_TRUE(e.state(r.id).active);
}

TEST(AlarmDeadband, ValueHoveringAtTheThresholdGivesExactlyOneTransition) {
  AlarmRule r = collision_rule();
  r.warning.reset();
  r.critical.reset();  // only the 350 mm alarm level, deadband 10 mm
  AlarmEngine e = engine_with(r);
  std::vector<AlarmTransition> all;
  double t = kT0;
  for (double v : {351.0, 345.0, 352.0, 341.0, 349.0, 340.0, 355.0, 343.0}) {
    const auto out = e.update(r.id, v, t += 0.1, kSteady);
    all.insert(all.end(), out.begin(), out.end());
  }
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].to, IsaState::kUnackActive);
  // Falling past threshold - deadband clears it.
  const auto out = e.update(r.id, 339.9, t += 0.1, kSteady);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].to, IsaState::kRtnUnack);
}

TEST(AlarmSeverity, EscalatesAndDeEscalatesWithTheValue) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  auto one = [&](double v, double t) {
    const auto out = e.update(r.id, v, t, kSteady);
    EXPECT_EQ(out.size(), 1u) << "value " << v;
    return out.empty() ? AlarmTransition{} : out[0];
  };
  AlarmTransition tr = one(300, kT0);
  EXPECT_EQ(tr.severity, Severity::kWarning);
  EXPECT_EQ(tr.limit, 280);
  ASSERT_TRUE(e.acknowledge(r.id, kT0 + 1, "op").ok);
  // A higher severity re-annunciates: ack_active -> unack_active.
  tr = one(366, kT0 + 2);
  EXPECT_EQ(tr.from, IsaState::kAckActive);
  EXPECT_EQ(tr.to, IsaState::kUnackActive);
  EXPECT_EQ(tr.from_severity, Severity::kWarning);
  EXPECT_EQ(tr.severity, Severity::kAlarm);
  EXPECT_EQ(tr.limit, 350);
  tr = one(430, kT0 + 3);
  EXPECT_EQ(tr.from, IsaState::kUnackActive);
  EXPECT_EQ(tr.to, IsaState::kUnackActive);
  EXPECT_EQ(tr.severity, Severity::kCritical);
  ASSERT_TRUE(e.acknowledge(r.id, kT0 + 4, "op").ok);
  // 415 is inside critical's deadband (420 - 10): no change.
  EXPECT_TRUE(e.update(r.id, 415, kT0 + 5, kSteady).empty());
  // A lower severity keeps the acknowledgement.
  tr = one(360, kT0 + 6);
  EXPECT_EQ(tr.from, IsaState::kAckActive);
  EXPECT_EQ(tr.to, IsaState::kAckActive);
  EXPECT_EQ(tr.severity, Severity::kAlarm);
  tr = one(100, kT0 + 7);
  EXPECT_EQ(tr.to, IsaState::kNormal);
  EXPECT_EQ(e.state(r.id).severity, Severity::kNone);
  EXPECT_EQ(e.state(r.id).limit, 280);  // when normal: the lowest threshold
  EXPECT_FALSE(e.state(r.id).since_s);
}

TEST(AlarmAcknowledge, MovesUnackActiveToAckActiveAndRtnUnackToNormal) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  CommandResult ack = e.acknowledge(r.id, kT0 + 1, "operator-7");
  ASSERT_TRUE(ack.ok) << ack.reason;
  ASSERT_EQ(ack.transitions.size(), 1u);
  EXPECT_EQ(ack.transitions[0].from, IsaState::kUnackActive);
  EXPECT_EQ(ack.transitions[0].to, IsaState::kAckActive);
  EXPECT_EQ(ack.transitions[0].cause, Cause::kAcknowledge);
  EXPECT_EQ(ack.transitions[0].who, "operator-7");
  EXPECT_TRUE(e.state(r.id).acked);
  EXPECT_TRUE(e.state(r.id).active);
  EXPECT_EQ(e.state(r.id).acked_by, "operator-7");
  // Acknowledged alarms return straight to normal.
  ASSERT_EQ(e.update(r.id, 0, kT0 + 2, kSteady).at(0).to, IsaState::kNormal);

  // Returned to normal unacknowledged, then acknowledged.
  e.update(r.id, 400, kT0 + 3, kSteady);
  ASSERT_EQ(e.update(r.id, 0, kT0 + 4, kSteady).at(0).to, IsaState::kRtnUnack);
  ack = e.acknowledge(r.id, kT0 + 5, "operator-7");
  ASSERT_TRUE(ack.ok);
  ASSERT_EQ(ack.transitions.size(), 1u);
  EXPECT_EQ(ack.transitions[0].from, IsaState::kRtnUnack);
  EXPECT_EQ(ack.transitions[0].to, IsaState::kNormal);
  EXPECT_EQ(e.state(r.id).isa, IsaState::kNormal);
}

TEST(AlarmAcknowledge, BadCommandsAreRefusedWithAReason) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  CommandResult res = e.acknowledge(r.id, kT0, "op");
  EXPECT_FALSE(res.ok);
  EXPECT_EQ(res.reason, "nothing to acknowledge: collision/catenary-3-4 is normal");
  EXPECT_TRUE(res.transitions.empty());
  res = e.acknowledge(amplitude_id(9), kT0, "op");
  EXPECT_FALSE(res.ok);
  EXPECT_EQ(res.reason, "unknown alarm amplitude/catenary-9");
  res = e.unshelve(r.id, kT0, "op");
  EXPECT_FALSE(res.ok);
  EXPECT_EQ(res.reason, "unshelve collision/catenary-3-4: not shelved");
  res = e.shelve(r.id, kT0 - 1, kT0, "op");
  EXPECT_FALSE(res.ok);
  res = e.shelve(r.id, kT0 + 9 * 3600.0, kT0, "op");  // past the 8 h maximum
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.reason.find("longest shelf"), std::string::npos) << res.reason;
  EXPECT_TRUE(e.update(amplitude_id(9), 1, kT0, kSteady).empty());
  EXPECT_FALSE(e.has(amplitude_id(9)));
}

TEST(AlarmShelving, ShelvedAlarmRaisesNothingUntilExpiryThenIsReEvaluated) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  CommandResult res = e.shelve(r.id, kT0 + 600, kT0, "op");
  ASSERT_TRUE(res.ok) << res.reason;
  ASSERT_EQ(res.transitions.size(), 1u);
  EXPECT_EQ(res.transitions[0].to, IsaState::kShelved);
  EXPECT_EQ(res.transitions[0].cause, Cause::kShelve);
  EXPECT_TRUE(e.update(r.id, 400, kT0 + 100, kSteady).empty());
  EXPECT_TRUE(e.update(r.id, 450, kT0 + 200, kSteady).empty());
  EXPECT_TRUE(e.tick(kT0 + 599).empty());
  EXPECT_TRUE(e.state(r.id).shelved);
  EXPECT_FALSE(e.state(r.id).active);
  EXPECT_EQ(*e.state(r.id).shelved_until_s, kT0 + 600);
  const auto out = e.tick(kT0 + 601);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].from, IsaState::kShelved);
  EXPECT_EQ(out[0].to, IsaState::kUnackActive);
  EXPECT_EQ(out[0].cause, Cause::kShelfExpiry);
  EXPECT_EQ(out[0].severity, Severity::kCritical);
  EXPECT_DOUBLE_EQ(out[0].t_s, kT0 + 600);
  EXPECT_FALSE(e.state(r.id).shelved);
  // since is when the condition itself became active (while shelved).
  EXPECT_DOUBLE_EQ(*e.state(r.id).since_s, kT0 + 100);
}

TEST(AlarmShelving, ConditionGoneBeforeExpiryReturnsToNormalAndUnshelveWorks) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  ASSERT_TRUE(e.shelve(r.id, kT0 + 600, kT0 + 1, "op").ok);
  EXPECT_TRUE(e.update(r.id, 0, kT0 + 2, kSteady).empty());
  const auto out = e.tick(kT0 + 700);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].to, IsaState::kNormal);

  ASSERT_TRUE(e.shelve(r.id, kT0 + 2000, kT0 + 800, "op").ok);
  e.update(r.id, 400, kT0 + 900, kSteady);
  const CommandResult res = e.unshelve(r.id, kT0 + 1000, "op2");
  ASSERT_TRUE(res.ok);
  ASSERT_EQ(res.transitions.size(), 1u);
  EXPECT_EQ(res.transitions[0].cause, Cause::kUnshelve);
  EXPECT_EQ(res.transitions[0].to, IsaState::kUnackActive);
  EXPECT_EQ(res.transitions[0].who, "op2");
}

TEST(AlarmSuppression, OutsideItsOperatingStatesAnAlarmIsSuppressedAndRaisesNothing) {
  // Resonance margin of catenary 2#: a low alarm (small margin is bad), meaningful only while
  // the winder runs steadily.
  AlarmRule r;
  r.id = resonance_id(2);
  r.unit = "%";
  r.direction = LimitDirection::kLow;
  r.warning = 5;
  r.alarm = 2;
  r.deadband = 0.5;
  r.meaningful_in = {OperatingState::kSteady};
  AlarmEngine e = engine_with(r);

  auto out = e.update(r.id, 1.0, kT0, kAccelerating);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].to, IsaState::kSuppressed);
  EXPECT_EQ(out[0].cause, Cause::kSuppress);
  for (int i = 1; i < 50; ++i) EXPECT_TRUE(e.update(r.id, 0.5, kT0 + i, kAccelerating).empty());
  const AlarmState& s = e.state(r.id);
  EXPECT_TRUE(s.suppressed);
  EXPECT_FALSE(s.active);
  EXPECT_EQ(s.isa, IsaState::kSuppressed);
  EXPECT_EQ(s.suppressed_reason, "winder accelerating; meaningful only while steady");

  out = e.update(r.id, 1.0, kT0 + 60, kSteady);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].from, IsaState::kSuppressed);
  EXPECT_EQ(out[0].to, IsaState::kNormal);
  EXPECT_EQ(out[0].cause, Cause::kUnsuppress);
  EXPECT_EQ(out[1].to, IsaState::kUnackActive);
  EXPECT_EQ(out[1].severity, Severity::kAlarm);
  EXPECT_EQ(out[1].limit, 2);

  // Leaving the meaningful state ends the active alarm as suppressed.
  out = e.set_context(kAccelerating, kT0 + 70);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].from, IsaState::kUnackActive);
  EXPECT_EQ(out[0].to, IsaState::kSuppressed);
  EXPECT_FALSE(e.state(r.id).active);
}

TEST(AlarmBoolean, StaleSensorUsesTheSameMachineryWithValueOneOrZero) {
  const AlarmRule r = boolean_rule(sensor_id("sheave-4-deflection"), Severity::kWarning,
                                   "sheave 4# deflection sensor stale", 2, 0);
  AlarmEngine e = engine_with(r);
  EXPECT_TRUE(e.update(r.id, 1, kT0, kSteady).empty());
  const auto out = e.tick(kT0 + 3);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].severity, Severity::kWarning);
  EXPECT_EQ(out[0].limit, 1);
  EXPECT_EQ(out[0].message, "sheave 4# deflection sensor stale: condition present");
  const auto back = e.update(r.id, 0, kT0 + 4, kSteady);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].to, IsaState::kRtnUnack);
}

TEST(AlarmMessage, CallerDetailIsUsedAndOtherwiseOneIsComposed) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  auto out = e.update(r.id, 366, kT0, kSteady);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].message, "catenaries 3# and 4#: 366 mm >= alarm limit 350 mm");
  const std::string detail =
      "catenaries 3# and 4#: predicted midspan amplitudes 165 + 201 mm = 366 mm, 105 % of the "
      "350 mm clear spacing";
  e.update(r.id, 367, kT0 + 1, kSteady, detail);
  EXPECT_EQ(e.state(r.id).message, detail);
  EXPECT_EQ(e.state(r.id).value, 367);
  EXPECT_EQ(e.state(r.id).unit, "mm");
}

TEST(AlarmEventIds, StrictlyIncreaseAcrossSnapshotAndRestore) {
  const AlarmRule r = collision_rule();
  AlarmRule other = collision_rule();
  other.id = collision_id(1);
  std::uint64_t last = 0;
  auto check = [&](const std::vector<AlarmTransition>& out) {
    for (const auto& t : out) {
      EXPECT_GT(t.event_id, last);
      last = t.event_id;
    }
  };
  EngineSnapshot snap;
  {
    AlarmEngine e = engine_with(r);
    check(e.update(r.id, 300, kT0, kSteady));
    check(e.update(r.id, 400, kT0 + 1, kSteady));
    check(e.acknowledge(r.id, kT0 + 2, "op").transitions);
    snap = e.snapshot();
    EXPECT_EQ(snap.next_event_id, last + 1);
  }
  std::string error;
  auto e2 = AlarmEngine::create({r, other}, &error);
  ASSERT_TRUE(e2) << error;
  EXPECT_TRUE(e2->restore(snap).empty());
  EXPECT_EQ(e2->state(r.id).isa, IsaState::kAckActive);
  EXPECT_EQ(e2->state(r.id).severity, Severity::kAlarm);
  EXPECT_DOUBLE_EQ(*e2->state(r.id).since_s, kT0);
  EXPECT_EQ(e2->state(r.id).last_event_id, last);
  check(e2->update(r.id, 0, kT0 + 3, kSteady));
  check(e2->update(other.id, 500, kT0 + 3, kSteady));
  EXPECT_EQ(last, 5u);

  // Restoring an older snapshot never moves ids back; ids used elsewhere are skipped.
  e2->restore(snap);
  e2->reserve_event_ids_through(41);
  const auto out = e2->update(r.id, 500, kT0 + 4, kSteady);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out[0].event_id, 42u);
}

TEST(AlarmRestore, AlarmsWithoutARuleAreDroppedWithANote) {
  const AlarmRule r = collision_rule();
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  AlarmRule other = collision_rule();
  other.id = collision_id(1);
  AlarmEngine e2 = engine_with(other);
  const auto notes = e2.restore(e.snapshot());
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("collision/catenary-3-4"), std::string::npos);
  EXPECT_EQ(e2.next_event_id(), 2u);
}

TEST(AlarmRules, InconsistentRulesAreReportedByName) {
  AlarmRule r = collision_rule();
  r.critical = 300;  // below the alarm threshold
  AlarmRule none;
  none.id = drum_deflection_id();
  std::string error;
  EXPECT_FALSE(AlarmEngine::create({r, none, collision_rule()}, &error));
  EXPECT_NE(error.find("alarm collision/catenary-3-4: critical threshold 300"), std::string::npos)
      << error;
  EXPECT_NE(error.find("alarm deflection/drum: no threshold"), std::string::npos) << error;
  EXPECT_NE(error.find("defined twice"), std::string::npos) << error;
}

TEST(AlarmTime, EarlierTimesAreTreatedAsTheLatestSeenAndNaNValuesOnlyAdvanceTime) {
  AlarmRule r = collision_rule();
  r.on_delay_s = 10;
  AlarmEngine e = engine_with(r);
  e.update(r.id, 400, kT0, kSteady);
  EXPECT_TRUE(e.update(r.id, 400, kT0 - 100, kSteady).empty());
  const auto out = e.update(r.id, std::nan(""), kT0 + 11, kSteady);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].t_s, kT0 + 10);
  EXPECT_EQ(*e.state(r.id).value, 400);
}

}  // namespace
}  // namespace catenary::alarm
