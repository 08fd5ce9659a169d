// The JSON of the alarm payloads (docs/alarms.md "Payloads"): the retained state on
// alarm/<type>/<subject> and one transition on event/alarm.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "catenary/alarm/alarm_marks.h"
#include "catenary/alarm/alarm_state.h"

namespace catenary::wire {

// The retained state: the contract's active, acked, severity, value, limit, unit, since,
// message, plus type, subject, state, shelved, shelved_until, shelved_by, suppressed,
// suppressed_reason, acked_by, updated, event_id, changed, boolean, reason, decided_value;
// and the policy's marks: degraded (string or null), held, held_since, held_reason.
nlohmann::json state_json(const alarm::AlarmState& s, const alarm::AlarmMarks& marks = {});
std::string state_payload(const alarm::AlarmState& s, const alarm::AlarmMarks& marks = {});

// One transition on event/alarm: id, type, subject, topic, from, to, cause, by, severity,
// from_severity, active, value, limit, unit, t, message, what, boolean, reason, decided_value,
// decided_t; and the marks when the transition happened (degraded, held).
nlohmann::json transition_json(const alarm::AlarmTransition& t, const alarm::AlarmMarks& marks = {});
std::string transition_payload(const alarm::AlarmTransition& t, const alarm::AlarmMarks& marks = {});

}  // namespace catenary::wire
