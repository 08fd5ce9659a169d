// Where an event comes from: the installation (one state directory) and the run (one start of
// the daemon on it). Stamped on every payload that records something that happened
// (event/alarm, event/trip, event/command) and on the alarm states (which carry the event_id
// of their transition), so that a receiver can deduplicate by
// (installation_id, run, id) even when a state directory is lost and its ids start again
// (docs/interface.md, "Event identity"; docs/fleet.md, "Deduplication of events").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "catenary/wire/message.h"

namespace catenary::wire {

inline constexpr std::string_view kInstallationIdField = "installation_id";
inline constexpr std::string_view kRunField = "run";

struct Origin {
  std::string installation_id;  // 32 lower-case hex digits (128 random bits); empty: none
  std::uint64_t run = 0;        // 1 at the first start on the state directory, +1 at each
};

// True for the kinds that carry the origin: alarm event, alarm state, reply, trip.
bool carries_origin(Kind kind);

// `payload` (a JSON object's text, as the wire encoders write it) with "installation_id" and
// "run" added as its last members. Unchanged when the origin is empty, or when the payload is
// not an object (an empty retained payload that clears a topic).
std::string with_origin(std::string_view payload, const Origin& origin);

// Stamps `m` when its kind carries the origin; once per message (the daemon stamps what the
// pipeline and the outputs produce, before the outbox and the broker see it).
void stamp_origin(OutMessage& m, const Origin& origin);

}  // namespace catenary::wire
