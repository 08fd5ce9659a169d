// What a transition says about itself: what it did (transition_kind) and how it was decided
// (reason, decided_value), checked against the rule's delays and deadband, not against text
// copied from a run: every number expected below is computed from the rule or the inputs.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <string>

#include "catenary/alarm/alarm_engine.h"
#include "engine_support.h"

namespace catenary::alarm {
namespace {

using testing::engine_with;
using testing::kAccelerating;
using testing::kSteady;
using testing::kT0;
// A copy, not `unit = "%"`: GCC 12 at -O3 warns falsely (-Wrestrict, GCC PR 105329) when a
// one-character literal is assigned to a std::string.
const std::string kPercent = "%";

// A tension imbalance rule as configured by default (daemon_config.cc): %, warning 7.5,
// alarm 10, critical 20, deadband 1, on-delay 10 s, off-delay 60 s.
AlarmRule imbalance_rule() {
  AlarmRule r;
  r.id = imbalance_id(3);
  r.description = "rope 3# tension imbalance";
  r.unit = kPercent;
  r.warning = 7.5;
  r.alarm = 10;
  r.critical = 20;
  r.deadband = 1;
  r.on_delay_s = 10;
  r.off_delay_s = 60;
  return r;
}

std::string g4(double v) { return fmt::format("{:.4g}", v); }

const char* kind(const AlarmTransition& t) {
  return transition_kind(t.from, t.to, t.from_severity, t.severity, t.cause);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The case of issue 17: imbalance/rope-3 went from warning to alarm "at 9.37 %" with the
// alarm limit at 10 %. The rule allows it: 10.4 % reached the alarm threshold, the on-delay
// ran, and 9.37 % is still inside the deadband (>= 10 - 1). The transition must say so.
TEST(TransitionReason, EscalationAtTheEndOfTheOnDelayNamesTheValueThatDecided) {
  const AlarmRule r = imbalance_rule();
  AlarmEngine e = engine_with(r);
  e.update(r.id, 8.0, kT0, kSteady);
  const auto raised = e.tick(kT0 + r.on_delay_s);
  ASSERT_EQ(raised.size(), 1u);
  EXPECT_STREQ(kind(raised[0]), "raised");
  EXPECT_EQ(raised[0].severity, Severity::kWarning);

  const double first = 10.4, held = 9.37;
  ASSERT_GE(first, *r.alarm);
  ASSERT_LT(held, *r.alarm);
  ASSERT_GE(held, *r.alarm - r.deadband);  // inside the deadband: the alarm level holds
  const double t_first = kT0 + 20;
  EXPECT_TRUE(e.update(r.id, first, t_first, kSteady).empty());
  EXPECT_TRUE(e.update(r.id, held, t_first + 5, kSteady).empty());
  const auto up = e.tick(t_first + r.on_delay_s + 1);
  ASSERT_EQ(up.size(), 1u);
  const AlarmTransition& t = up[0];
  EXPECT_STREQ(kind(t), "escalated");
  EXPECT_EQ(t.from_severity, Severity::kWarning);
  EXPECT_EQ(t.severity, Severity::kAlarm);
  EXPECT_DOUBLE_EQ(t.t_s, t_first + r.on_delay_s);  // at the delay's deadline
  ASSERT_TRUE(t.value && t.decided_value && t.decided_t_s);
  EXPECT_DOUBLE_EQ(*t.value, held);
  EXPECT_DOUBLE_EQ(*t.decided_value, first);
  EXPECT_DOUBLE_EQ(*t.decided_t_s, t_first);
  EXPECT_TRUE(contains(t.reason, "≥ " + g4(*r.alarm) + " %")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "for " + g4(r.on_delay_s) + " s")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "from " + g4(first) + " %")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "now " + g4(held) + " %")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "inside the " + g4(r.deadband) + " % deadband")) << t.reason;
  EXPECT_FALSE(t.boolean);
  // The message does not claim the value reaches the limit it no longer reaches.
  EXPECT_EQ(t.message.find(">="), std::string::npos) << t.message;
  EXPECT_TRUE(contains(t.message, "inside the " + g4(r.deadband) + " % deadband")) << t.message;

  // The retained state carries the same decision.
  const AlarmState& s = e.state(r.id);
  EXPECT_EQ(s.reason, t.reason);
  ASSERT_TRUE(s.decided_value);
  EXPECT_DOUBLE_EQ(*s.decided_value, first);
  EXPECT_EQ(s.last_event_id, t.event_id);
}

// Falling: the level left is the alarm's, so the test is value < 10 - 1 for the off-delay;
// a value back above 9 (but under 10) at the deadline does not undo it.
TEST(TransitionReason, DeEscalationSaysWhichEdgeWasCrossedAndForHowLong) {
  const AlarmRule r = imbalance_rule();
  AlarmEngine e = engine_with(r);
  e.update(r.id, 12.0, kT0, kSteady);
  ASSERT_EQ(e.tick(kT0 + r.on_delay_s).size(), 1u);  // raised straight to alarm
  const double below = 8.9, back = 9.7, t_below = kT0 + 30;
  ASSERT_LT(below, *r.alarm - r.deadband);
  ASSERT_GE(below, *r.warning);
  ASSERT_LT(back, *r.alarm);  // not the alarm level again: the warning level stays
  EXPECT_TRUE(e.update(r.id, below, t_below, kSteady).empty());
  EXPECT_TRUE(e.update(r.id, back, t_below + 30, kSteady).empty());
  EXPECT_TRUE(e.tick(t_below + r.off_delay_s - 1).empty());
  const auto down = e.tick(t_below + r.off_delay_s);
  ASSERT_EQ(down.size(), 1u);
  const AlarmTransition& t = down[0];
  EXPECT_STREQ(kind(t), "de-escalated");
  EXPECT_EQ(t.severity, Severity::kWarning);
  ASSERT_TRUE(t.decided_value && t.value);
  EXPECT_DOUBLE_EQ(*t.decided_value, below);
  EXPECT_DOUBLE_EQ(*t.value, back);
  EXPECT_TRUE(contains(t.reason, "< " + g4(*r.alarm - r.deadband) + " %")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "alarm limit " + g4(*r.alarm) + " %")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "for " + g4(r.off_delay_s) + " s")) << t.reason;
  EXPECT_TRUE(contains(t.reason, "now " + g4(back) + " %")) << t.reason;
  EXPECT_FALSE(contains(t.reason, "inside the")) << t.reason;

  // Clearing from warning, unacknowledged: "cleared, unacknowledged".
  const double low = *r.warning - r.deadband - 0.5;
  e.update(r.id, low, t_below + 100, kSteady);
  const auto cleared = e.tick(t_below + 100 + r.off_delay_s);
  ASSERT_EQ(cleared.size(), 1u);
  EXPECT_STREQ(kind(cleared[0]), "cleared, unacknowledged");
  EXPECT_TRUE(contains(cleared[0].reason, "< " + g4(*r.warning - r.deadband) + " %")) << cleared[0].reason;
  // Acknowledged afterwards: back to normal, by whom.
  const auto ack = e.acknowledge(r.id, t_below + 200, "operator-7");
  ASSERT_TRUE(ack.ok);
  ASSERT_EQ(ack.transitions.size(), 1u);
  EXPECT_STREQ(kind(ack.transitions[0]), "acknowledged");
  EXPECT_TRUE(contains(ack.transitions[0].reason, "by operator-7")) << ack.transitions[0].reason;
}

// A yes/no condition says present/absent, never "1 limit 1".
TEST(TransitionReason, BooleanConditionIsPresentOrAbsent) {
  const AlarmRule r = boolean_rule(equalizer_id(1), Severity::kAlarm, "equilibrator cylinder 1#", 30, 60);
  ASSERT_TRUE(r.boolean);
  AlarmEngine e = engine_with(r);
  EXPECT_TRUE(e.state(r.id).boolean);
  e.update(r.id, 1, kT0, kSteady);
  const auto on = e.tick(kT0 + 30);
  ASSERT_EQ(on.size(), 1u);
  EXPECT_TRUE(on[0].boolean);
  EXPECT_STREQ(kind(on[0]), "raised");
  EXPECT_EQ(on[0].reason, "present for 30 s");
  EXPECT_TRUE(contains(on[0].message, "condition present")) << on[0].message;
  e.update(r.id, 0, kT0 + 40, kSteady);
  const auto off = e.tick(kT0 + 100);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_EQ(off[0].reason, "absent for 60 s");
  EXPECT_STREQ(kind(off[0]), "cleared, unacknowledged");
}

// A low alarm (resonance margin), meaningful only while steady: suppression says why, its
// end says that the condition starts again with the on-delay (so "normal" right after it
// is not a claim that the margin is fine).
TEST(TransitionReason, SuppressionAndItsEndSayWhy) {
  AlarmRule r;
  r.id = resonance_id(4);
  r.unit = kPercent;
  r.direction = LimitDirection::kLow;
  r.warning = 5;
  r.alarm = 3;
  r.critical = 1;
  r.deadband = 0.5;
  r.on_delay_s = 10;
  r.meaningful_in = {OperatingState::kSteady};
  AlarmEngine e = engine_with(r);
  e.update(r.id, 4.0, kT0, kSteady);
  const auto raised = e.tick(kT0 + r.on_delay_s);
  ASSERT_EQ(raised.size(), 1u);
  EXPECT_TRUE(contains(raised[0].reason, "≤ " + g4(*r.warning) + " %")) << raised[0].reason;

  const auto sup = e.set_context(kAccelerating, kT0 + 20);
  ASSERT_EQ(sup.size(), 1u);
  EXPECT_STREQ(kind(sup[0]), "suppressed");
  EXPECT_TRUE(contains(sup[0].reason, "accelerating")) << sup[0].reason;
  EXPECT_TRUE(contains(sup[0].reason, "steady")) << sup[0].reason;

  const auto unsup = e.update(r.id, 0.951, kT0 + 30, kSteady);
  ASSERT_EQ(unsup.size(), 1u);
  EXPECT_STREQ(kind(unsup[0]), "unsuppressed");
  EXPECT_EQ(unsup[0].to, IsaState::kNormal);
  EXPECT_TRUE(contains(unsup[0].reason, "judged afresh")) << unsup[0].reason;
  EXPECT_TRUE(contains(unsup[0].reason, "on-delay " + g4(r.on_delay_s) + " s")) << unsup[0].reason;
  // ... and the margin inside the critical limit raises it after the on-delay, from normal.
  const auto again = e.tick(kT0 + 30 + r.on_delay_s);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_STREQ(kind(again[0]), "raised");
  EXPECT_EQ(again[0].severity, Severity::kCritical);
  EXPECT_TRUE(contains(again[0].reason, "≤ " + g4(*r.critical) + " %")) << again[0].reason;

  // Leaving a low alarm: the value above threshold + deadband.
  const auto cleared = e.update(r.id, 6.0, kT0 + 100, kSteady);  // no off-delay: at once
  ASSERT_EQ(cleared.size(), 1u);
  EXPECT_TRUE(contains(cleared[0].reason, "> " + g4(*r.warning + r.deadband) + " %")) << cleared[0].reason;
}

TEST(TransitionKind, NamesEveryCause) {
  using I = IsaState;
  using S = Severity;
  EXPECT_STREQ(transition_kind(I::kNormal, I::kUnackActive, S::kNone, S::kWarning, Cause::kCondition), "raised");
  EXPECT_STREQ(transition_kind(I::kRtnUnack, I::kUnackActive, S::kNone, S::kAlarm, Cause::kCondition), "raised");
  EXPECT_STREQ(transition_kind(I::kAckActive, I::kUnackActive, S::kWarning, S::kCritical, Cause::kCondition),
               "escalated");
  EXPECT_STREQ(transition_kind(I::kUnackActive, I::kUnackActive, S::kCritical, S::kWarning, Cause::kCondition),
               "de-escalated");
  EXPECT_STREQ(transition_kind(I::kAckActive, I::kNormal, S::kAlarm, S::kNone, Cause::kCondition), "cleared");
  EXPECT_STREQ(transition_kind(I::kShelved, I::kShelved, S::kNone, S::kNone, Cause::kShelve), "re-shelved");
  EXPECT_STREQ(transition_kind(I::kNormal, I::kShelved, S::kNone, S::kNone, Cause::kShelve), "shelved");
  EXPECT_STREQ(transition_kind(I::kShelved, I::kNormal, S::kNone, S::kNone, Cause::kUnshelve), "unshelved");
  EXPECT_STREQ(transition_kind(I::kShelved, I::kUnackActive, S::kNone, S::kAlarm, Cause::kShelfExpiry),
               "shelf ended");
  EXPECT_STREQ(transition_kind(I::kSuppressed, I::kNormal, S::kNone, S::kNone, Cause::kUnsuppress), "unsuppressed");
}

}  // namespace
}  // namespace catenary::alarm
