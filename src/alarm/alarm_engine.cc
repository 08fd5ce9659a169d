#include "catenary/alarm/alarm_engine.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <fmt/format.h>

namespace catenary::alarm {

namespace {

constexpr double kNever = std::numeric_limits<double>::infinity();
constexpr Severity kLevels[] = {Severity::kWarning, Severity::kAlarm, Severity::kCritical};

bool is_active(IsaState s) { return s == IsaState::kUnackActive || s == IsaState::kAckActive; }
bool needs_ack(IsaState s) { return s == IsaState::kUnackActive || s == IsaState::kRtnUnack; }

int sign(int v) { return (v > 0) - (v < 0); }

std::string number_text(double v) { return fmt::format("{:.4g}", v); }

std::string with_unit(double v, const std::string& unit) {
  return unit.empty() ? number_text(v) : number_text(v) + " " + unit;
}

// The condition level of value v given the level `held` so far: the highest severity whose
// threshold v reaches, or a severity up to `held` that v has not yet left by more than the
// deadband (high alarms clear below threshold - deadband, low alarms above threshold +
// deadband). This hysteresis is what keeps a value hovering at a threshold from chattering.
Severity level_for(const AlarmRule& r, Severity held, double v) {
  const bool high = r.direction == LimitDirection::kHigh;
  Severity level = Severity::kNone;
  for (Severity s : kLevels) {
    const auto th = r.threshold(s);
    if (!th) continue;
    const bool reached = high ? v >= *th : v <= *th;
    const bool kept = s <= held && (high ? v >= *th - r.deadband : v <= *th + r.deadband);
    if (reached || kept) level = s;
  }
  return level;
}

// A level the rule configures: the highest configured one not above `s`, else the lowest
// configured (used when a restored state was saved under another rule).
Severity configured_level(const AlarmRule& r, Severity s) {
  if (s == Severity::kNone) return s;
  Severity out = Severity::kNone;
  for (Severity l : kLevels)
    if (l <= s && r.threshold(l)) out = l;
  return out == Severity::kNone ? r.lowest_severity() : out;
}

// Sets the ISA state and everything derived from it.
void set_isa(AlarmState& st, const AlarmRule& rule, const ConditionTracker& tr, IsaState isa,
             double t_s) {
  const bool was_active = st.active;
  st.isa = isa;
  st.active = is_active(isa);
  st.acked = !needs_ack(isa);
  st.severity = st.active ? tr.debounced : Severity::kNone;
  st.limit = rule.threshold(st.active ? st.severity : rule.lowest_severity()).value_or(0);
  if (st.active && !was_active) st.since_s = tr.active_since_s.value_or(t_s);
  if (isa == IsaState::kUnackActive || isa == IsaState::kRtnUnack) st.acked_by.clear();
  if (isa == IsaState::kNormal || isa == IsaState::kShelved || isa == IsaState::kSuppressed)
    st.since_s.reset();
}

}  // namespace

AlarmEngine::Published AlarmEngine::published(const AlarmState& s) {
  return {s.isa, s.severity, s.shelved, s.suppressed, s.shelved_until_s};
}

AlarmEngine::AlarmEngine(std::vector<AlarmRule> rules) {
  for (AlarmRule& r : rules) {
    assert(r.check().empty());
    Entry e;
    e.record.state.id = r.id;
    e.record.state.unit = r.unit;
    e.record.state.boolean = r.boolean;
    e.record.state.limit = r.threshold(r.lowest_severity()).value_or(0);
    e.rule = std::move(r);
    const AlarmId id = e.rule.id;
    entries_[id] = std::move(e);
    refresh_message(entries_[id]);
  }
}

std::optional<AlarmEngine> AlarmEngine::create(std::vector<AlarmRule> rules, std::string* error) {
  std::string problems;
  std::set<AlarmId> seen;
  for (const AlarmRule& r : rules) {
    if (std::string why = r.check(); !why.empty()) problems += why + "\n";
    if (!seen.insert(r.id).second) problems += "alarm " + r.id.text() + ": defined twice\n";
  }
  if (!problems.empty()) {
    if (error) *error = problems;
    return std::nullopt;
  }
  return AlarmEngine(std::move(rules));
}

double AlarmEngine::clamp_time(const Entry& e, double t_s) const {
  const auto& last = e.record.tracker.last_t_s;
  return last && t_s < *last ? *last : t_s;
}

void AlarmEngine::refresh_message(Entry& e) {
  AlarmState& st = e.record.state;
  const ConditionTracker& tr = e.record.tracker;
  const AlarmRule& r = e.rule;
  const std::string name = r.display_name();
  if (!tr.detail.empty()) {
    st.message = tr.detail;
  } else if (!st.value) {
    st.message = name + ": no value yet";
  } else if (r.boolean || (r.unit.empty() && r.threshold(r.lowest_severity()) == 1.0 &&
                            (*st.value == 0 || *st.value == 1))) {
    st.message = name + (*st.value >= 0.5 ? ": condition present" : ": condition absent");
  } else {
    const char* cmp = r.direction == LimitDirection::kHigh ? " >= " : " <= ";
    const Severity level = tr.condition;
    const double th = r.threshold(level).value_or(0);
    const bool reached = r.direction == LimitDirection::kHigh ? *st.value >= th : *st.value <= th;
    if (level != Severity::kNone && reached) {
      st.message = name + ": " + with_unit(*st.value, r.unit) + cmp + severity_name(level) +
                   " limit " + with_unit(th, r.unit);
    } else if (level != Severity::kNone) {
      // Held by the deadband: the value no longer reaches the limit, and the message says so.
      st.message = name + ": " + with_unit(*st.value, r.unit) + ", inside the " + with_unit(r.deadband, r.unit) +
                   " deadband of the " + severity_name(level) + " limit " + with_unit(th, r.unit);
    } else {
      const Severity low = r.lowest_severity();
      st.message = name + ": " + with_unit(*st.value, r.unit) + ", " + severity_name(low) +
                   " limit " + with_unit(r.threshold(low).value_or(0), r.unit);
    }
  }
}

std::string AlarmEngine::reason_for(const Entry& e, const Published& before, double t_s, Cause cause,
                                    const std::string& who) const {
  const AlarmState& st = e.record.state;
  const ConditionTracker& tr = e.record.tracker;
  const AlarmRule& r = e.rule;
  const auto held = [&](double v) { return r.boolean ? std::string(v >= 0.5 ? "present" : "absent") : with_unit(v, r.unit); };
  const std::string now = st.value ? "; now " + held(*st.value) : std::string();
  const std::string by = who.empty() ? std::string() : " by " + who;
  switch (cause) {
    case Cause::kAcknowledge: return "acknowledged" + by + now;
    case Cause::kShelve:
      return "shelved" + by + " for " + number_text(st.shelved_until_s.value_or(t_s) - t_s) + " s" + now;
    case Cause::kUnshelve: return "taken off the shelf" + by + now;
    case Cause::kShelfExpiry:
      return std::string("the shelf ended; condition ") + (tr.debounced != Severity::kNone ? "present" : "absent") + now;
    case Cause::kSuppress: return st.suppressed_reason;
    case Cause::kRemoved: return "its rule is no longer in the configuration" + now;
    case Cause::kUnsuppress:
      return "winder " + r.meaningful_in.text() + " again: judged afresh from the next value" +
             (r.on_delay_s > 0 ? " (on-delay " + number_text(r.on_delay_s) + " s)" : std::string());
    case Cause::kCondition: break;
  }
  // The condition's own test: rising to a level needs its threshold reached for the on-delay;
  // falling needs the value past the threshold of the level it left, less the deadband, for
  // the off-delay. The delay counts from the first value that met the test.
  const bool high = r.direction == LimitDirection::kHigh;
  const bool rising = st.severity > before.severity;
  const double delay_s = rising ? r.on_delay_s : r.off_delay_s;
  const std::string for_delay = delay_s > 0 ? " for " + number_text(delay_s) + " s" : std::string();
  const std::string from =
      tr.level_value && st.value && *tr.level_value != *st.value && !r.boolean ? " (from " + held(*tr.level_value) + ")" : std::string();
  if (r.boolean) return std::string(rising ? "present" : "absent") + for_delay;
  std::string test;
  bool inside_deadband = false;
  if (rising) {
    const double th = r.threshold(st.severity).value_or(0);
    test = std::string(high ? "≥ " : "≤ ") + with_unit(th, r.unit);
    inside_deadband = st.value && (high ? *st.value < th : *st.value > th);
  } else {
    // The lowest configured level above the one the alarm fell to: the threshold it left.
    Severity left = Severity::kNone;
    for (Severity l : kLevels)
      if (l > st.severity && l <= before.severity && r.threshold(l)) { left = l; break; }
    const double th = r.threshold(left == Severity::kNone ? r.lowest_severity() : left).value_or(0);
    const double edge = high ? th - r.deadband : th + r.deadband;
    test = std::string(high ? "< " : "> ") + with_unit(edge, r.unit);
    if (r.deadband > 0)
      test += std::string(" (") + severity_name(left == Severity::kNone ? r.lowest_severity() : left) +
              " limit " + with_unit(th, r.unit) + (high ? " − " : " + ") + with_unit(r.deadband, r.unit) +
              " deadband)";
    inside_deadband = false;
  }
  std::string out = test + for_delay + from + now;
  if (inside_deadband) out += ", inside the " + with_unit(r.deadband, r.unit) + " deadband";
  return out;
}

// Brings one alarm to event time t_s. Deadlines (a delay ending, a shelf expiring) that fall
// at or before t_s take effect in time order at their own time, with the held condition.
void AlarmEngine::advance(Entry& e, double t_s, Out& out) {
  AlarmState& st = e.record.state;
  ConditionTracker& tr = e.record.tracker;
  for (;;) {
    double delay_due = kNever;
    if (tr.condition != tr.debounced && tr.pending_since_s)
      delay_due = *tr.pending_since_s +
                  (tr.condition > tr.debounced ? e.rule.on_delay_s : e.rule.off_delay_s);
    const double shelf_due = st.shelved && st.shelved_until_s ? *st.shelved_until_s : kNever;
    const double due = std::min(delay_due, shelf_due);
    if (!(due <= t_s)) break;
    const Published before = published(st);
    if (shelf_due <= delay_due) {
      st.shelved = false;
      st.shelved_until_s.reset();
      st.shelved_by.clear();
      reconcile(e, before, shelf_due, Cause::kShelfExpiry, {}, out);
    } else {
      const Severity old = tr.debounced;
      tr.debounced = tr.condition;
      tr.pending_since_s.reset();
      if (old == Severity::kNone) tr.active_since_s = delay_due;
      if (tr.debounced == Severity::kNone) tr.active_since_s.reset();
      reconcile(e, before, delay_due, Cause::kCondition, {}, out);
    }
  }
  tr.last_t_s = tr.last_t_s ? std::max(*tr.last_t_s, t_s) : t_s;
  st.updated_s = tr.last_t_s;
}

void AlarmEngine::apply_context(Entry& e, OperatingContext ctx, double t_s, Out& out) {
  AlarmState& st = e.record.state;
  const bool meaningful = e.rule.meaningful_in.contains(ctx.state);
  if (meaningful != st.suppressed) return;
  const Published before = published(st);
  if (!meaningful) {
    // Outside its operating states the condition means nothing: forget it, so that a return
    // to a meaningful state starts afresh (with the on-delay) from the next value.
    st.suppressed = true;
    st.suppressed_reason = std::string("winder ") + operating_state_name(ctx.state) +
                           "; meaningful only while " + e.rule.meaningful_in.text();
    ConditionTracker& tr = e.record.tracker;
    tr.condition = tr.debounced = Severity::kNone;
    tr.pending_since_s.reset();
    tr.active_since_s.reset();
    tr.level_value.reset();
    tr.level_since_s.reset();
  } else {
    st.suppressed = false;
    st.suppressed_reason.clear();
  }
  reconcile(e, before, t_s, meaningful ? Cause::kUnsuppress : Cause::kSuppress, {}, out);
}

// The on/off-delay timer runs while the condition differs from the debounced level in one
// direction; it restarts when the direction changes and stops when they agree again.
void AlarmEngine::set_condition(Entry& e, Severity level, double t_s) {
  ConditionTracker& tr = e.record.tracker;
  const int old_dir = sign(static_cast<int>(tr.condition) - static_cast<int>(tr.debounced));
  const int new_dir = sign(static_cast<int>(level) - static_cast<int>(tr.debounced));
  tr.condition = level;
  if (new_dir == 0) tr.pending_since_s.reset();
  else if (new_dir != old_dir || !tr.pending_since_s) tr.pending_since_s = t_s;
}

void AlarmEngine::reconcile(Entry& e, const Published& before, double t_s, Cause cause,
                            const std::string& who, Out& out) {
  AlarmState& st = e.record.state;
  const ConditionTracker& tr = e.record.tracker;
  const bool present = tr.debounced != Severity::kNone;
  IsaState isa = st.isa;
  if (st.shelved) {
    isa = IsaState::kShelved;
  } else if (st.suppressed) {
    isa = IsaState::kSuppressed;
  } else {
    switch (st.isa) {
      case IsaState::kShelved:
      case IsaState::kSuppressed:
        // Off the shelf or back in a meaningful state: re-evaluated from the condition.
        isa = present ? IsaState::kUnackActive : IsaState::kNormal;
        break;
      case IsaState::kUnackActive:
        isa = present ? IsaState::kUnackActive : IsaState::kRtnUnack;
        break;
      case IsaState::kAckActive:
        // A higher severity re-annunciates (needs a new acknowledgement); a lower one does not.
        isa = !present ? IsaState::kNormal
              : tr.debounced > st.severity ? IsaState::kUnackActive
                                           : IsaState::kAckActive;
        break;
      case IsaState::kNormal:
      case IsaState::kRtnUnack:
        isa = present ? IsaState::kUnackActive : st.isa;
        break;
    }
  }
  set_isa(st, e.rule, tr, isa, t_s);
  emit_if_changed(e, before, t_s, cause, who, out);
}

void AlarmEngine::emit_if_changed(Entry& e, const Published& before, double t_s, Cause cause,
                                  const std::string& who, Out& out) {
  refresh_message(e);
  if (published(e.record.state) == before) return;
  out.push_back(transition(e, before, t_s, cause, who));
}

AlarmTransition AlarmEngine::transition(Entry& e, const Published& before, double t_s, Cause cause,
                                        const std::string& who) {
  AlarmState& st = e.record.state;
  AlarmTransition tr;
  tr.event_id = next_event_id_++;
  tr.id = st.id;
  tr.from = before.isa;
  tr.to = st.isa;
  tr.from_severity = before.severity;
  tr.severity = st.severity;
  tr.value = st.value;
  tr.limit = st.limit;
  tr.unit = st.unit;
  tr.t_s = t_s;
  tr.message = st.message;
  tr.cause = cause;
  tr.who = who;
  tr.boolean = e.rule.boolean;
  tr.reason = reason_for(e, before, t_s, cause, who);
  const ConditionTracker& ct = e.record.tracker;
  if (cause == Cause::kCondition && ct.level_value) {
    tr.decided_value = ct.level_value;
    tr.decided_t_s = ct.level_since_s;
  } else {
    tr.decided_value = st.value;
    tr.decided_t_s = st.value ? std::optional<double>(t_s) : std::nullopt;
  }
  st.last_event_id = tr.event_id;
  st.last_change_s = t_s;
  st.reason = tr.reason;
  st.decided_value = tr.decided_value;
  return tr;
}

std::optional<AlarmTransition> AlarmEngine::remove(const AlarmId& id, double t_s) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return std::nullopt;
  Entry& e = it->second;
  const Published before = published(e.record.state);
  AlarmState& st = e.record.state;
  st.shelved = st.suppressed = false;
  st.shelved_until_s.reset();
  e.record.tracker.debounced = Severity::kNone;
  set_isa(st, e.rule, e.record.tracker, IsaState::kNormal, t_s);
  refresh_message(e);
  // Always one transition, even from normal: the event says the alarm is gone.
  AlarmTransition tr = transition(e, before, t_s, Cause::kRemoved, {});
  entries_.erase(it);
  return tr;
}

std::vector<AlarmTransition> AlarmEngine::remove_unconfigured(const EngineSnapshot& snapshot, double t_s) {
  std::vector<AlarmTransition> out;
  for (const AlarmRecord& rec : snapshot.alarms) {
    const AlarmId& id = rec.state.id;
    if (has(id)) continue;
    reserve_event_ids_through(rec.state.last_event_id);
    // The rule it had is gone: one of its type stands in for the message and the limit (any
    // rule keeps remove() well defined: it sets no severity).
    AlarmRule rule;
    for (const auto& [other, e] : entries_)
      if (other.type == id.type) {
        rule = e.rule;
        break;
      }
    rule.id = id;
    rule.description.clear();
    rule.unit = rec.state.unit;
    rule.boolean = rec.state.boolean;
    entries_.emplace(id, Entry{std::move(rule), rec});
    if (auto tr = remove(id, t_s)) out.push_back(std::move(*tr));
  }
  return out;
}

std::vector<AlarmTransition> AlarmEngine::update(const AlarmId& id, double value, double t_s,
                                                 OperatingContext ctx, std::string detail) {
  Out out;
  const auto it = entries_.find(id);
  if (it == entries_.end() || !std::isfinite(t_s)) return out;
  Entry& e = it->second;
  const double t = clamp_time(e, t_s);
  advance(e, t, out);
  apply_context(e, ctx, t, out);
  if (std::isfinite(value)) {
    e.record.state.value = value;
    e.record.tracker.detail = std::move(detail);
    if (!e.record.state.suppressed) {
      ConditionTracker& ct = e.record.tracker;
      const Severity level = level_for(e.rule, ct.condition, value);
      if (level != ct.condition || !ct.level_value) {
        ct.level_value = value;
        ct.level_since_s = t;
      }
      set_condition(e, level, t);
    }
    refresh_message(e);
    advance(e, t, out);  // a zero delay falls due at once
  }
  return out;
}

std::vector<AlarmTransition> AlarmEngine::set_context(OperatingContext ctx, double t_s) {
  Out out;
  if (!std::isfinite(t_s)) return out;
  for (auto& [id, e] : entries_) {
    const double t = clamp_time(e, t_s);
    advance(e, t, out);
    apply_context(e, ctx, t, out);
  }
  return out;
}

std::vector<AlarmTransition> AlarmEngine::tick(double t_s) {
  Out out;
  if (!std::isfinite(t_s)) return out;
  for (auto& [id, e] : entries_) advance(e, clamp_time(e, t_s), out);
  return out;
}

namespace {
CommandResult refused(std::string reason, std::vector<AlarmTransition> transitions = {}) {
  CommandResult r;
  r.ok = false;
  r.reason = std::move(reason);
  r.transitions = std::move(transitions);
  return r;
}
}  // namespace

CommandResult AlarmEngine::acknowledge(const AlarmId& id, double t_s, const std::string& who) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return refused("unknown alarm " + id.text());
  if (!std::isfinite(t_s)) return refused("acknowledge " + id.text() + ": time is not a finite number");
  Entry& e = it->second;
  CommandResult r;
  const double t = clamp_time(e, t_s);
  advance(e, t, r.transitions);
  AlarmState& st = e.record.state;
  if (!needs_ack(st.isa))
    return refused("nothing to acknowledge: " + id.text() + " is " + isa_state_name(st.isa),
                   std::move(r.transitions));
  const Published before = published(st);
  set_isa(st, e.rule, e.record.tracker,
          st.isa == IsaState::kUnackActive ? IsaState::kAckActive : IsaState::kNormal, t);
  st.acked_by = who;
  emit_if_changed(e, before, t, Cause::kAcknowledge, who, r.transitions);
  r.ok = true;
  return r;
}

CommandResult AlarmEngine::shelve(const AlarmId& id, double until_s, double t_s,
                                  const std::string& who) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return refused("unknown alarm " + id.text());
  Entry& e = it->second;
  if (!std::isfinite(t_s) || !std::isfinite(until_s))
    return refused("shelve " + id.text() + ": times must be finite numbers");
  if (!(until_s > t_s))
    return refused("shelve " + id.text() + ": the shelf must end after the command time");
  if (e.rule.max_shelve_s > 0 && until_s - t_s > e.rule.max_shelve_s)
    return refused("shelve " + id.text() + ": " + number_text(until_s - t_s) +
                   " s is longer than the longest shelf allowed, " +
                   number_text(e.rule.max_shelve_s) + " s");
  CommandResult r;
  const double t = clamp_time(e, t_s);
  advance(e, t, r.transitions);
  AlarmState& st = e.record.state;
  const Published before = published(st);
  st.shelved = true;
  st.shelved_until_s = until_s;
  st.shelved_by = who;
  reconcile(e, before, t, Cause::kShelve, who, r.transitions);
  r.ok = true;
  return r;
}

CommandResult AlarmEngine::unshelve(const AlarmId& id, double t_s, const std::string& who) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return refused("unknown alarm " + id.text());
  if (!std::isfinite(t_s)) return refused("unshelve " + id.text() + ": time is not a finite number");
  Entry& e = it->second;
  CommandResult r;
  const double t = clamp_time(e, t_s);
  advance(e, t, r.transitions);
  AlarmState& st = e.record.state;
  if (!st.shelved)
    return refused("unshelve " + id.text() + ": not shelved", std::move(r.transitions));
  const Published before = published(st);
  st.shelved = false;
  st.shelved_until_s.reset();
  st.shelved_by.clear();
  reconcile(e, before, t, Cause::kUnshelve, who, r.transitions);
  r.ok = true;
  return r;
}

const AlarmState* AlarmEngine::find(const AlarmId& id) const {
  const auto it = entries_.find(id);
  return it == entries_.end() ? nullptr : &it->second.record.state;
}

const AlarmState& AlarmEngine::state(const AlarmId& id) const {
  static const AlarmState kBlank;
  const AlarmState* s = find(id);
  assert(s && "AlarmEngine::state of an unknown alarm");
  return s ? *s : kBlank;
}

const AlarmRule* AlarmEngine::rule(const AlarmId& id) const {
  const auto it = entries_.find(id);
  return it == entries_.end() ? nullptr : &it->second.rule;
}

std::vector<AlarmState> AlarmEngine::all_states() const {
  std::vector<AlarmState> out;
  out.reserve(entries_.size());
  for (const auto& [id, e] : entries_) out.push_back(e.record.state);
  return out;
}

void AlarmEngine::reserve_event_ids_through(std::uint64_t used_id) {
  if (used_id >= next_event_id_) next_event_id_ = used_id + 1;
}

EngineSnapshot AlarmEngine::snapshot() const {
  EngineSnapshot s;
  s.next_event_id = next_event_id_;
  for (const auto& [id, e] : entries_) s.alarms.push_back(e.record);
  return s;
}

std::vector<std::string> AlarmEngine::restore(const EngineSnapshot& snapshot) {
  std::vector<std::string> notes;
  reserve_event_ids_through(snapshot.next_event_id > 0 ? snapshot.next_event_id - 1 : 0);
  for (const AlarmRecord& rec : snapshot.alarms) {
    reserve_event_ids_through(rec.state.last_event_id);
    const auto it = entries_.find(rec.state.id);
    if (it == entries_.end()) {
      notes.push_back("alarm " + rec.state.id.text() +
                      " of the saved state has no rule any more: its state is dropped");
      continue;
    }
    Entry& e = it->second;
    e.record = rec;
    // The rule may have changed since the state was saved: keep levels it configures and
    // re-derive what follows from the ISA state and the flags.
    ConditionTracker& tr = e.record.tracker;
    tr.condition = configured_level(e.rule, tr.condition);
    tr.debounced = configured_level(e.rule, tr.debounced);
    AlarmState& st = e.record.state;
    st.unit = e.rule.unit;
    st.boolean = e.rule.boolean;
    IsaState isa = st.shelved ? IsaState::kShelved : st.suppressed ? IsaState::kSuppressed : st.isa;
    if (is_active(isa) && tr.debounced == Severity::kNone) isa = IsaState::kRtnUnack;
    const auto since = st.since_s;
    set_isa(st, e.rule, tr, isa, since.value_or(0));
    if (isa == IsaState::kRtnUnack || is_active(isa)) st.since_s = since;
    refresh_message(e);
  }
  return notes;
}

}  // namespace catenary::alarm
