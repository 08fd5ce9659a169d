#include "catenary/alarm/alarm_rule.h"

#include <cmath>

namespace catenary::alarm {

std::optional<double> AlarmRule::threshold(Severity s) const {
  switch (s) {
    case Severity::kWarning: return warning;
    case Severity::kAlarm: return alarm;
    case Severity::kCritical: return critical;
    case Severity::kNone: break;
  }
  return std::nullopt;
}

Severity AlarmRule::lowest_severity() const {
  for (Severity s : {Severity::kWarning, Severity::kAlarm, Severity::kCritical})
    if (threshold(s)) return s;
  return Severity::kNone;
}

std::string AlarmRule::check() const {
  const std::string who = "alarm " + id.text() + ": ";
  if (std::string why = check_subject(id); !why.empty()) return who + why;
  if (lowest_severity() == Severity::kNone) return who + "no threshold (warning, alarm or critical)";
  std::optional<double> previous;
  for (Severity s : {Severity::kWarning, Severity::kAlarm, Severity::kCritical}) {
    const auto th = threshold(s);
    if (!th) continue;
    if (!std::isfinite(*th)) return who + severity_name(s) + " threshold is not a finite number";
    if (previous) {
      const bool ordered = direction == LimitDirection::kHigh ? *th > *previous : *th < *previous;
      if (!ordered)
        return who + severity_name(s) + " threshold " + std::to_string(*th) + " must be " +
               (direction == LimitDirection::kHigh ? "above" : "below") +
               " the lower severity's " + std::to_string(*previous);
    }
    previous = th;
  }
  if (!(deadband >= 0) || !std::isfinite(deadband)) return who + "deadband must be >= 0";
  if (!(on_delay_s >= 0) || !std::isfinite(on_delay_s)) return who + "on_delay_s must be >= 0";
  if (!(off_delay_s >= 0) || !std::isfinite(off_delay_s)) return who + "off_delay_s must be >= 0";
  if (!(max_shelve_s >= 0) || !std::isfinite(max_shelve_s)) return who + "max_shelve_s must be >= 0";
  if (meaningful_in.empty()) return who + "meaningful in no operating state";
  return {};
}

AlarmRule boolean_rule(AlarmId id, Severity severity, std::string description,
                       double on_delay_s, double off_delay_s) {
  AlarmRule r;
  r.id = std::move(id);
  r.description = std::move(description);
  switch (severity) {
    case Severity::kWarning: r.warning = 1; break;
    case Severity::kCritical: r.critical = 1; break;
    default: r.alarm = 1; break;
  }
  r.on_delay_s = on_delay_s;
  r.off_delay_s = off_delay_s;
  r.boolean = true;
  return r;
}

}  // namespace catenary::alarm
