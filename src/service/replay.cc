#include "catenary/service/replay.h"

#include <cstdio>
#include <fstream>
#include <iostream>

#include "catenary/alarm/alarm_json.h"
#include "catenary/ingest/recorded_log.h"
#include "catenary/service/monitor.h"

namespace catenary::service {

namespace {

void write_out(std::ostream& out, double t_s, std::vector<OutMessage>& messages, ReplaySummary& summary) {
  for (const OutMessage& m : messages) {
    ingest::LogRecord r{t_s, m.topic, m.payload, m.retain};
    ingest::write_log_record(out, r);
    ++summary.published;
    if (m.event_id) ++summary.alarm_transitions;
  }
  messages.clear();
}

}  // namespace

ReplaySummary replay_log(const DaemonConfig& config, std::istream& log, std::ostream& out) {
  ReplaySummary summary;
  InlinePredictor predictor;
  Monitor monitor(config, predictor);
  std::vector<OutMessage> pending;
  for (OutMessage& m : monitor.alarm_states()) pending.push_back(std::move(m));
  ingest::LogReader reader(log);
  double clock_s = 0;
  bool started = false;
  for (;;) {
    const ingest::LogLine line = reader.next();
    if (line.kind == ingest::LogLine::Kind::kEnd) break;
    if (line.kind != ingest::LogLine::Kind::kRecord) {
      ++summary.bad_lines;
      summary.notes.push_back(line.error);
      continue;
    }
    const double t = line.record.receive_time_s;
    if (!started) {
      started = true;
      clock_s = t;
      write_out(out, clock_s, pending, summary);
    }
    // The clock never goes back, even if the log's receive times do.
    if (t > clock_s) clock_s = t;
    monitor.tick(clock_s, pending);
    monitor.on_message(line.record.topic, line.record.payload, clock_s, pending);
    write_out(out, clock_s, pending, summary);
    ++summary.records;
  }
  if (started) {
    // One last evaluation at the final message's time (later, every stream would be stale).
    monitor.tick(clock_s, pending);
    write_out(out, clock_s, pending, summary);
  }
  for (const OutMessage& m : monitor.alarm_states()) {
    const nlohmann::json j = nlohmann::json::parse(m.payload, nullptr, false);
    if (!j.is_object() || !j.value("active", false)) continue;
    summary.active_alarms.push_back(j.value("type", std::string()) + "/" + j.value("subject", std::string()) +
                                    " " + j.value("severity", std::string()) + " " + j.value("state", std::string()));
  }
  return summary;
}

int run_replay(const DaemonConfig& config, const std::string& log_file, const std::string& out_file,
               std::string* error) {
  std::ifstream log(log_file, std::ios::binary);
  if (!log) {
    if (error) *error = "cannot open the log " + log_file;
    return 1;
  }
  std::ofstream file;
  if (!out_file.empty()) {
    file.open(out_file, std::ios::binary | std::ios::trunc);
    if (!file) {
      if (error) *error = "cannot write " + out_file;
      return 1;
    }
  }
  std::ostream& out = out_file.empty() ? std::cout : file;
  const ReplaySummary s = replay_log(config, log, out);
  out.flush();
  for (const std::string& note : s.notes) std::fprintf(stderr, "%s: %s\n", log_file.c_str(), note.c_str());
  std::fprintf(stderr, "replayed %zu messages (%zu bad lines); %zu published, %zu alarm transitions\n",
               s.records, s.bad_lines, s.published, s.alarm_transitions);
  std::fprintf(stderr, "active alarms at the end: %zu\n", s.active_alarms.size());
  for (const std::string& a : s.active_alarms) std::fprintf(stderr, "  %s\n", a.c_str());
  if (!out) {
    if (error) *error = "writing the output failed";
    return 1;
  }
  return 0;
}

}  // namespace catenary::service
