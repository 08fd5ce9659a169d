// Names of the alarm enums as they appear in payloads and configuration.
#include <array>
#include <utility>

#include "catenary/alarm/alarm_state.h"
#include "catenary/alarm/operating_context.h"
#include "catenary/alarm/severity.h"

namespace catenary::alarm {

namespace {
template <typename E, size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& table, E value) {
  for (const auto& [e, name] : table)
    if (e == value) return name;
  return "unknown";
}
template <typename E, size_t N>
std::optional<E> parse_of(const std::array<std::pair<E, const char*>, N>& table,
                          const std::string& name) {
  for (const auto& [e, n] : table)
    if (name == n) return e;
  return std::nullopt;
}

constexpr std::array<std::pair<Severity, const char*>, 4> kSeverities{{
    {Severity::kNone, "none"},
    {Severity::kWarning, "warning"},
    {Severity::kAlarm, "alarm"},
    {Severity::kCritical, "critical"},
}};
constexpr std::array<std::pair<IsaState, const char*>, 6> kIsaStates{{
    {IsaState::kNormal, "normal"},
    {IsaState::kUnackActive, "unack_active"},
    {IsaState::kAckActive, "ack_active"},
    {IsaState::kRtnUnack, "rtn_unack"},
    {IsaState::kShelved, "shelved"},
    {IsaState::kSuppressed, "suppressed"},
}};
constexpr std::array<std::pair<Cause, const char*>, 8> kCauses{{
    {Cause::kCondition, "condition"},
    {Cause::kAcknowledge, "ack"},
    {Cause::kShelve, "shelve"},
    {Cause::kUnshelve, "unshelve"},
    {Cause::kShelfExpiry, "expiry"},
    {Cause::kSuppress, "suppress"},
    {Cause::kUnsuppress, "unsuppress"},
    {Cause::kRemoved, "removed"},
}};
constexpr std::array<std::pair<OperatingState, const char*>, 5> kOperatingStates{{
    {OperatingState::kStopped, "stopped"},
    {OperatingState::kAccelerating, "accelerating"},
    {OperatingState::kSteady, "steady"},
    {OperatingState::kDecelerating, "decelerating"},
    {OperatingState::kUnknown, "unknown"},
}};
}  // namespace

const char* severity_name(Severity s) { return name_of(kSeverities, s); }
std::optional<Severity> parse_severity(const std::string& n) { return parse_of(kSeverities, n); }
const char* isa_state_name(IsaState s) { return name_of(kIsaStates, s); }
std::optional<IsaState> parse_isa_state(const std::string& n) { return parse_of(kIsaStates, n); }
const char* cause_name(Cause c) { return name_of(kCauses, c); }
std::optional<Cause> parse_cause(const std::string& n) { return parse_of(kCauses, n); }
const char* operating_state_name(OperatingState s) { return name_of(kOperatingStates, s); }
std::optional<OperatingState> parse_operating_state(const std::string& n) {
  return parse_of(kOperatingStates, n);
}

const char* transition_kind(IsaState from, IsaState to, Severity from_severity, Severity severity,
                            Cause cause) {
  const auto active = [](IsaState s) { return s == IsaState::kUnackActive || s == IsaState::kAckActive; };
  switch (cause) {
    case Cause::kAcknowledge: return "acknowledged";
    case Cause::kShelve: return from == IsaState::kShelved ? "re-shelved" : "shelved";
    case Cause::kUnshelve: return "unshelved";
    case Cause::kShelfExpiry: return "shelf ended";
    case Cause::kSuppress: return "suppressed";
    case Cause::kUnsuppress: return "unsuppressed";
    case Cause::kRemoved: return "removed";
    case Cause::kCondition: break;
  }
  if (active(to) && !active(from)) return "raised";
  if (active(to)) return severity > from_severity ? "escalated" : severity < from_severity ? "de-escalated" : "changed";
  if (to == IsaState::kRtnUnack) return "cleared, unacknowledged";
  if (to == IsaState::kNormal) return "cleared";
  return "changed";
}

std::string OperatingStateSet::text() const {
  std::string out;
  for (const auto& [s, name] : kOperatingStates)
    if (contains(s)) out += (out.empty() ? "" : ", ") + std::string(name);
  return out.empty() ? "no state" : out;
}

}  // namespace catenary::alarm
