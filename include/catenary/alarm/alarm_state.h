// What the engine tells the world about one alarm: its state (published retained on
// alarm/<type>/<subject>) and its transitions (published on event/alarm, each with an id).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "catenary/alarm/alarm_id.h"
#include "catenary/alarm/severity.h"

namespace catenary::alarm {

// ISA-18.2 alarm states as published. The first four are the annunciation states; shelved
// (by an operator, until a time) and suppressed (by design: outside the operating states in
// which the alarm is meaningful) take precedence over them.
enum class IsaState {
  kNormal,       // condition clear, nothing to acknowledge
  kUnackActive,  // condition present, not acknowledged
  kAckActive,    // condition present, acknowledged
  kRtnUnack,     // condition cleared before it was acknowledged
  kShelved,
  kSuppressed,
};

const char* isa_state_name(IsaState s);  // "normal", "unack_active", "ack_active", "rtn_unack", ...
std::optional<IsaState> parse_isa_state(const std::string& name);

// Why a transition happened.
enum class Cause {
  kCondition,    // the value (after deadband and delays) changed the severity
  kAcknowledge,  // an operator acknowledged
  kShelve,       // an operator shelved (or re-shelved with a new end)
  kUnshelve,     // an operator took it off the shelf
  kShelfExpiry,  // the shelf's end time passed
  kSuppress,     // the operating state left the rule's meaningful states
  kUnsuppress,   // ... and came back
  kRemoved,      // its rule left the configuration (a reload): the alarm is gone
};

const char* cause_name(Cause c);  // "condition", "ack", "shelve", "unshelve", "expiry", ...
std::optional<Cause> parse_cause(const std::string& name);

struct AlarmState {
  AlarmId id;
  IsaState isa = IsaState::kNormal;
  bool active = false;     // unack_active or ack_active
  bool acked = true;       // false in unack_active and rtn_unack (something to acknowledge)
  Severity severity = Severity::kNone;  // kNone unless active
  std::optional<double> value;          // the latest value; nullopt before the first
  double limit = 0;        // threshold of the current severity; when not active, of the lowest
  std::string unit;
  std::optional<double> since_s;        // epoch s (event time) the alarm became active; kept
                                        // in rtn_unack, nullopt when normal, shelved, suppressed
  std::string message;     // human-readable condition, e.g. "catenaries 3# and 4#: ..."
  bool shelved = false;
  std::optional<double> shelved_until_s;
  std::string shelved_by;
  bool suppressed = false;
  std::string suppressed_reason;        // "winder accelerating; meaningful only while steady"
  std::string acked_by;                 // who acknowledged the current episode
  std::optional<double> updated_s;      // event time of the latest value or tick
  std::uint64_t last_event_id = 0;      // id of the transition that produced this state; 0: none
  std::optional<double> last_change_s;  // event time of that transition
  bool boolean = false;                 // a yes/no condition: value 1 present, 0 absent
  std::string reason;                   // how that transition was decided (AlarmTransition::reason)
  std::optional<double> decided_value;  // the value that decided it (AlarmTransition::decided_value)
};

struct AlarmTransition {
  std::uint64_t event_id = 0;  // unique, strictly increasing over the engine's life (persisted)
  AlarmId id;
  IsaState from = IsaState::kNormal, to = IsaState::kNormal;
  Severity from_severity = Severity::kNone, severity = Severity::kNone;
  std::optional<double> value;
  double limit = 0;
  std::string unit;
  double t_s = 0;       // event time of the transition (an expired delay's deadline, not the
                        // time the expiry was noticed)
  std::string message;
  Cause cause = Cause::kCondition;
  std::string who;      // operator for ack/shelve/unshelve; empty otherwise
  bool boolean = false; // a yes/no condition: value 1 present, 0 absent
  // How it was decided, in words: the rule's test, the delay it held for, the value that met
  // it first and the value now, e.g. "≥ 10 % for 10 s (from 10.4 %); now 9.37 %, inside the
  // 1 % deadband"; for the other causes who or what did it ("winder accelerating; ...").
  std::string reason;
  // Condition transitions: the value that first met the test, at decided_t_s (the value may
  // have moved since, within the deadband: `value` is the one held at t_s). Other causes:
  // the value held at t_s.
  std::optional<double> decided_value;
  std::optional<double> decided_t_s;
};

// What a transition did, in one or two words: "raised", "escalated", "de-escalated",
// "cleared", "cleared, unacknowledged", "acknowledged", "shelved", "re-shelved", "unshelved",
// "shelf ended", "suppressed", "unsuppressed", "changed".
const char* transition_kind(IsaState from, IsaState to, Severity from_severity, Severity severity,
                            Cause cause);

}  // namespace catenary::alarm
