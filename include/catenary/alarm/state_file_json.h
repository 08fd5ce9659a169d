// The JSON of the saved alarm engine state (the state file alarms.json, docs/alarms.md
// "State file"). The published alarm payloads are the wire format's (wire/alarm_payloads.h).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/json/reader.h"

namespace catenary::alarm {

// The engine's saved state: {"format": "catenaryd-alarm-state", "version": 1,
// "next_event_id": N, "alarms": [{"type", "subject", "state": {...}, "tracker": {...}}]}.
nlohmann::json snapshot_json(const EngineSnapshot& s);
// nullopt when anything is wrong, with every problem (by key path) in `problems`.
std::optional<EngineSnapshot> read_snapshot(const nlohmann::json& doc, json::Problems& problems);

}  // namespace catenary::alarm
