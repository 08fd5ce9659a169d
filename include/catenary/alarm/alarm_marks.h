// What the alarm policy says about how an alarm was evaluated, beside the engine's state:
// published with it (docs/alarms.md "Payloads") but not part of the ISA-18.2 state, so a
// change of a mark is no transition. Plain data; the evaluator keeps it, the payloads show it.
#pragma once

#include <optional>
#include <string>

namespace catenary::alarm {

struct AlarmMarks {
  // Non-empty while the alarm is evaluated from a degraded input (the operating state from
  // the fallback without a current speed stream): why, e.g. "no current speed stream: ...".
  std::string degraded;
  // True while the condition cannot be observed in the present operating state (a groove's
  // deflection while the wheels stand, a resonance margin outside steady speed) and the alarm
  // keeps the state of its last observation instead of being suppressed.
  bool held = false;
  std::optional<double> held_since_s;  // event time the hold began
  std::string held_reason;

  bool operator==(const AlarmMarks&) const = default;
};

}  // namespace catenary::alarm
