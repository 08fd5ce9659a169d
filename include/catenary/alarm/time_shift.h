// Every absolute time an alarm carries, moved by one offset: what the service shows (payloads,
// the saved states) is its own clock plus the wall clock's steps (docs/daemon.md, "Clock").
// Durations (a rule's delays, a shelf's length) are differences of these times and do not
// change. Pure.
#pragma once

#include <optional>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/alarm/alarm_marks.h"
#include "catenary/alarm/alarm_state.h"

namespace catenary::alarm {

// Each returns its argument with every time in it moved by offset_s (s; nullopt stays).
AlarmState shifted(AlarmState s, double offset_s);
AlarmTransition shifted(AlarmTransition t, double offset_s);
AlarmMarks shifted(AlarmMarks m, double offset_s);
EngineSnapshot shifted(EngineSnapshot snapshot, double offset_s);

// The latest event time an alarm of the snapshot has seen (nullopt: none has seen any). A
// saved state later than the clock at start was saved before the clock stepped back while
// the service was down.
std::optional<double> latest_time_s(const EngineSnapshot& snapshot);

}  // namespace catenary::alarm
