// JSON of the alarm payloads (retained alarm/<type>/<subject> states, event/alarm transitions)
// and of the saved engine state. The only place that knows these shapes (docs/alarms.md).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/alarm/alarm_state.h"
#include "catenary/json/reader.h"

namespace catenary::alarm {

// The topic of the transition events, relative to the prefix.
inline constexpr const char* kEventTopic = "event/alarm";

// Compact text that never throws: invalid UTF-8 in strings is replaced (U+FFFD).
std::string dump_payload(const nlohmann::json& j);

// A number, or null when NaN or infinite (which JSON cannot carry).
nlohmann::json number_or_null(double v);
nlohmann::json number_or_null(const std::optional<double>& v);

// The retained state: the contract's active, acked, severity, value, limit, unit, since,
// message, plus type, subject, state, shelved, shelved_until, shelved_by, suppressed,
// suppressed_reason, acked_by, updated, event_id, changed.
nlohmann::json state_json(const AlarmState& s);
std::string state_payload(const AlarmState& s);

// One transition on event/alarm: id, type, subject, topic, from, to, cause, by, severity,
// from_severity, active, value, limit, unit, t, message.
nlohmann::json transition_json(const AlarmTransition& t);
std::string transition_payload(const AlarmTransition& t);

// The engine's saved state: {"format": "catenaryd-alarm-state", "version": 1,
// "next_event_id": N, "alarms": [{"type", "subject", "state": {...}, "tracker": {...}}]}.
nlohmann::json snapshot_json(const EngineSnapshot& s);
// nullopt when anything is wrong, with every problem (by key path) in `problems`.
std::optional<EngineSnapshot> read_snapshot(const nlohmann::json& doc, json::Problems& problems);

}  // namespace catenary::alarm
