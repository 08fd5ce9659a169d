// Replaying a recorded sensor log through the monitoring pipeline with no broker: as fast as
// possible, the log's receive times as the clock, predictions inline, so the same log gives
// byte-identical output every time.
#pragma once

#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "catenary/config/monitor_config.h"
#include "catenary/service/output.h"

namespace catenary::service {

struct ReplaySummary {
  size_t records = 0;           // log lines replayed
  size_t bad_lines = 0;         // lines that were not log records (reported, skipped)
  size_t published = 0;         // messages the service would have published
  size_t alarm_transitions = 0;
  double first_t_s = 0, last_t_s = 0;     // the log's first and last receive times (event time)
  // Alarm transitions per hour of event time (the EEMUA 191 measure of an alarm rate); 0 for
  // a log shorter than a second.
  double transitions_per_hour() const {
    return last_t_s - first_t_s >= 1 ? double(alarm_transitions) * 3600 / (last_t_s - first_t_s) : 0;
  }
  std::vector<std::string> active_alarms;  // "<type>/<subject> <severity> <state>" at the end
  std::vector<std::string> notes;          // bad lines with their numbers, restore notes
};

// Replays `log` and writes every message the service would publish to `out` as one JSON
// line {"t", "topic", "payload", "retain"} (t: the clock when it was produced). `outputs`
// are driven as the daemon drives them (service/output.h): their answers are written too,
// their commands go through the pipeline's command path.
ReplaySummary replay_log(const config::MonitorConfig& config, std::istream& log, std::ostream& out,
                         std::span<Output* const> outputs = {});

// The `catenaryd --replay LOG [--out FILE]` command: out_file empty writes to stdout. A
// summary goes to stderr. Returns the exit code (0 ok, 1 the files could not be used).
int run_replay(const config::MonitorConfig& config, const std::string& log_file,
               const std::string& out_file, std::string* error, std::span<Output* const> outputs = {});

}  // namespace catenary::service
