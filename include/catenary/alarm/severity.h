// Alarm severities, ordered: none (normal) < warning < alarm < critical.
#pragma once

#include <optional>
#include <string>

namespace catenary::alarm {

enum class Severity : int { kNone = 0, kWarning = 1, kAlarm = 2, kCritical = 3 };

const char* severity_name(Severity s);  // "none", "warning", "alarm", "critical"
std::optional<Severity> parse_severity(const std::string& name);

}  // namespace catenary::alarm
