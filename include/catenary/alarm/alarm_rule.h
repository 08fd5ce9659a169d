// The rule of one alarm: severity thresholds on a value with a unit, deadband, on/off delays
// and the operating states in which the alarm is meaningful (docs/alarms.md, "Rules").
#pragma once

#include <optional>
#include <string>

#include "catenary/alarm/alarm_id.h"
#include "catenary/alarm/operating_context.h"
#include "catenary/alarm/severity.h"

namespace catenary::alarm {

enum class LimitDirection {
  kHigh,  // a severity's condition holds while value >= its threshold (amplitude, deflection)
  kLow,   // ... while value <= its threshold (a resonance margin that is small)
};

struct AlarmRule {
  AlarmId id;
  std::string description;  // "catenaries 3# and 4# collision risk"; default "<type>/<subject>"
  std::string unit;         // of value, thresholds and deadband: "mm", "%", "Hz", "" for booleans
  LimitDirection direction = LimitDirection::kHigh;
  // Thresholds of the configured severities (at least one). High: warning < alarm < critical;
  // low: warning > alarm > critical.
  std::optional<double> warning, alarm, critical;
  // A severity's condition, once on, holds until the value falls back past threshold - deadband
  // (high; threshold + deadband for low), so a value hovering at a threshold does not chatter.
  double deadband = 0;
  // The condition for a higher severity must hold for on_delay_s of event time before the
  // alarm takes it; a lower one (or none) must hold for off_delay_s before it drops to it.
  double on_delay_s = 0;
  double off_delay_s = 0;
  // Outside these states the alarm is suppressed (not meaningful, e.g. resonance margins
  // while the winder accelerates) and raises nothing.
  OperatingStateSet meaningful_in = OperatingStateSet::all();
  // Longest shelf an operator may set; 0 means no limit.
  double max_shelve_s = 8 * 3600.0;
  // A yes/no condition (value 1 present, 0 absent): shown as present/absent, not as a number.
  bool boolean = false;

  // The threshold of a severity, nullopt when not configured (or for kNone).
  std::optional<double> threshold(Severity s) const;
  // The lowest configured severity (the first one a rising value reaches).
  Severity lowest_severity() const;
  std::string display_name() const { return description.empty() ? id.text() : description; }

  // Empty when the rule is consistent; else one sentence naming the alarm and what is wrong.
  std::string check() const;
};

// A boolean condition (sensor stale, equalizer stuck) through the same machinery: value 1
// (condition present) or 0, a single threshold 1 at `severity`, no deadband, no unit.
AlarmRule boolean_rule(AlarmId id, Severity severity, std::string description,
                       double on_delay_s = 0, double off_delay_s = 0);

}  // namespace catenary::alarm
