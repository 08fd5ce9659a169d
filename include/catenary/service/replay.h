// Replaying a recorded sensor log through the monitoring pipeline with no broker: as fast as
// possible, the log's receive times as the clock, predictions inline, so the same log gives
// byte-identical output every time.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "catenary/service/daemon_config.h"

namespace catenary::service {

struct ReplaySummary {
  size_t records = 0;           // log lines replayed
  size_t bad_lines = 0;         // lines that were not log records (reported, skipped)
  size_t published = 0;         // messages the service would have published
  size_t alarm_transitions = 0;
  std::vector<std::string> active_alarms;  // "<type>/<subject> <severity> <state>" at the end
  std::vector<std::string> notes;          // bad lines with their numbers, restore notes
};

// Replays `log` and writes every message the service would publish to `out` as one JSON
// line {"t", "topic", "payload", "retain"} (t: the clock when it was produced).
ReplaySummary replay_log(const DaemonConfig& config, std::istream& log, std::ostream& out);

// The `catenaryd --replay LOG [--out FILE]` command: out_file empty writes to stdout. A
// summary goes to stderr. Returns the exit code (0 ok, 1 the files could not be used).
int run_replay(const DaemonConfig& config, const std::string& log_file,
               const std::string& out_file, std::string* error);

}  // namespace catenary::service
