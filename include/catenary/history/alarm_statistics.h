// The alarm figures a safety review asks for (EEMUA 191 / ISA-18.2 style), from the stored
// alarm transitions of a period. Pure.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "catenary/history/trip_record.h"

namespace catenary::history {

struct AlarmCount {
  std::string alarm;        // "<type>/<subject>"
  std::size_t raised = 0;
  double share_pct = 0;     // of all raised in the period
};

struct StandingAlarm {
  std::string alarm;
  std::string severity;
  double since_t_s = 0;
  double active_s = 0;      // until the period's end
};

struct AlarmStatistics {
  double from_t_s = 0, to_t_s = 0;
  std::size_t raised = 0;                  // annunciations: transitions into unack_active by condition
  double per_10_min = 0;                   // average over the period
  std::size_t peak_per_10_min = 0;         // the busiest 10-minute interval (from from_t_s)
  std::size_t intervals = 0;               // 10-minute intervals in the period
  double flood_pct = 0;                    // share of intervals with more than 10 (EEMUA's flood)
  std::vector<StandingAlarm> standing;     // active at the period's end, longest first
  std::vector<AlarmCount> chattering;      // raised >= 3 times within 60 s
  std::vector<AlarmCount> most_frequent;   // the ten most raised, most first
};

// Events ascending by t. Transitions before from_t_s count for the alarms' states (standing)
// but not for the rates.
AlarmStatistics alarm_statistics(const std::vector<AlarmEventRecord>& events, double from_t_s, double to_t_s);

}  // namespace catenary::history
