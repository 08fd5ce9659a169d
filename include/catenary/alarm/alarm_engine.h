// The alarm engine: turns values (in event time) and operator commands into ISA-18.2 alarm
// states and numbered transitions. Pure logic: no clock, no I/O (docs/alarms.md).
//
// Time: every call carries the event time t_s (epoch seconds of the data, never the wall
// clock). Between calls the latest value is held (sample-and-hold), so a delay or a shelf that
// ends between two calls takes effect at its own deadline, with the held value, whatever the
// call rate. Per alarm, time never runs backwards: an earlier t_s is treated as the latest
// time already seen by that alarm.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "catenary/alarm/alarm_rule.h"
#include "catenary/alarm/alarm_state.h"
#include "catenary/alarm/operating_context.h"

namespace catenary::alarm {

// The condition of one alarm before annunciation: the hysteretic level of the held value
// and the delayed (debounced) severity. Persisted with the state.
struct ConditionTracker {
  Severity condition = Severity::kNone;   // level of the held value, after deadband
  Severity debounced = Severity::kNone;   // level after on/off delays
  std::optional<double> pending_since_s;  // condition has differed from debounced since then
  std::optional<double> active_since_s;   // debounced became active (from none) at this time
  std::optional<double> last_t_s;         // latest event time seen by this alarm
  std::string detail;                     // the caller's message for the held value
  // The value that brought the condition to its present level, and when (what a transition
  // at the end of a delay was decided on).
  std::optional<double> level_value;
  std::optional<double> level_since_s;
};

struct AlarmRecord {
  AlarmState state;
  ConditionTracker tracker;
};

// The whole engine state as a plain struct (saved by the state store).
struct EngineSnapshot {
  std::uint64_t next_event_id = 1;
  std::vector<AlarmRecord> alarms;  // ordered by id
};

// Outcome of an operator command. Never thrown: ok == false names the reason.
struct CommandResult {
  bool ok = false;
  std::string reason;
  // Transitions the command caused, preceded by any that fell due up to its time.
  std::vector<AlarmTransition> transitions;
};

class AlarmEngine {
 public:
  // Precondition: every rule passes AlarmRule::check() and ids are unique (use create()
  // to get the problems as a message instead). A later duplicate id replaces an earlier.
  explicit AlarmEngine(std::vector<AlarmRule> rules);
  // nullopt and one line per problem in `error` when a rule is inconsistent or an id repeats.
  static std::optional<AlarmEngine> create(std::vector<AlarmRule> rules, std::string* error);

  // A new value of alarm `id` at event time t_s, in operating context `ctx`. `detail`, when
  // given, is the human-readable message for this value (the engine composes one otherwise).
  // A non-finite value carries no information: only time advances. An unknown id returns
  // nothing (has() tells).
  std::vector<AlarmTransition> update(const AlarmId& id, double value, double t_s,
                                      OperatingContext ctx, std::string detail = {});
  // Applies an operating context to every alarm at t_s (suppression starts or ends).
  std::vector<AlarmTransition> set_context(OperatingContext ctx, double t_s);
  // Advances every alarm to t_s: delays and shelves that end by then take effect.
  std::vector<AlarmTransition> tick(double t_s);

  // unack_active -> ack_active, rtn_unack -> normal; anything else is refused.
  CommandResult acknowledge(const AlarmId& id, double t_s, const std::string& who);
  // Shelves until until_s (> t_s, at most the rule's max_shelve_s ahead); re-shelving a
  // shelved alarm moves its end. A shelved alarm raises nothing; at until_s it is
  // re-evaluated (unack_active when its condition is then present, else normal).
  CommandResult shelve(const AlarmId& id, double until_s, double t_s, const std::string& who);
  CommandResult unshelve(const AlarmId& id, double t_s, const std::string& who);

  // Takes the alarm out (its rule left the configuration): one last transition, to normal
  // with no severity, cause kRemoved, whatever it was (an active alarm too: nobody can
  // acknowledge it any more). Nothing when the id is unknown.
  std::optional<AlarmTransition> remove(const AlarmId& id, double t_s);
  // The same for each alarm of a saved snapshot that has no rule here (restore() drops
  // them: a state file of a larger hoist): its saved state ends with a `removed` transition,
  // so that receivers of its retained state and events learn it is gone. In snapshot order.
  std::vector<AlarmTransition> remove_unconfigured(const EngineSnapshot& snapshot, double t_s);

  bool has(const AlarmId& id) const { return entries_.count(id) != 0; }
  const AlarmState* find(const AlarmId& id) const;
  // Precondition: has(id). (Returns a blank normal state otherwise.)
  const AlarmState& state(const AlarmId& id) const;
  std::vector<AlarmState> all_states() const;  // ordered by id
  // Calls visit(state) for each alarm in id order, without copying (visit must not change
  // the engine).
  template <typename Visit>
  void for_each_state(Visit&& visit) const {
    for (const auto& [id, e] : entries_) visit(e.record.state);
  }
  const AlarmRule* rule(const AlarmId& id) const;

  std::uint64_t next_event_id() const { return next_event_id_; }
  // Ids already used elsewhere (e.g. found in the outbox at start) are never reissued.
  void reserve_event_ids_through(std::uint64_t used_id);

  EngineSnapshot snapshot() const;
  // Takes the states of the alarms that still have rules; returns one note per alarm of the
  // snapshot that has none (dropped). Alarms without a record keep their current state.
  // next_event_id never decreases and ends above every restored last_event_id.
  std::vector<std::string> restore(const EngineSnapshot& snapshot);

 private:
  struct Entry {
    AlarmRule rule;
    AlarmRecord record;
  };
  using Out = std::vector<AlarmTransition>;

  // What a change is detected on: a transition is emitted when any of these changes.
  struct Published {
    IsaState isa;
    Severity severity;
    bool shelved, suppressed;
    std::optional<double> shelved_until_s;
    bool operator==(const Published&) const = default;
  };
  static Published published(const AlarmState& s);

  double clamp_time(const Entry& e, double t_s) const;
  void advance(Entry& e, double t_s, Out& out);
  void apply_context(Entry& e, OperatingContext ctx, double t_s, Out& out);
  void set_condition(Entry& e, Severity level, double t_s);
  // Recomputes the published state from the tracker and flags and emits what changed.
  void reconcile(Entry& e, const Published& before, double t_s, Cause cause,
                 const std::string& who, Out& out);
  // A transition (with the next event id) when published(state) differs from `before`.
  void emit_if_changed(Entry& e, const Published& before, double t_s, Cause cause,
                       const std::string& who, Out& out);
  // The transition from `before` to the entry's state now, with the next event id; the
  // state records it as its last change.
  AlarmTransition transition(Entry& e, const Published& before, double t_s, Cause cause, const std::string& who);
  void refresh_message(Entry& e);
  // How a transition from `before` to the present state was decided, in words.
  std::string reason_for(const Entry& e, const Published& before, double t_s, Cause cause,
                         const std::string& who) const;

  std::map<AlarmId, Entry> entries_;
  std::uint64_t next_event_id_ = 1;
};

}  // namespace catenary::alarm
