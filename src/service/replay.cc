#include "catenary/service/replay.h"

#include <cstdio>
#include <fstream>
#include <iostream>

#include "catenary/service/monitor.h"
#include "catenary/wire/recorded_log.h"

namespace catenary::service {

namespace {

void write_records(std::ostream& out, const wire::Topics& topics, double t_s,
                   const std::vector<wire::OutMessage>& messages, ReplaySummary& summary) {
  for (const wire::OutMessage& m : messages) {
    wire::LogRecord r{t_s, topics.full(m.path), m.payload, m.retain()};
    wire::write_log_record(out, r);
    ++summary.published;
    if (m.event_id) ++summary.alarm_transitions;
  }
}

// As the daemon does (daemon.cc, Daemon::handle): the messages, then each output's answers.
void write_out(std::ostream& out, Monitor& monitor, double t_s, std::vector<wire::OutMessage>& messages,
               std::span<Output* const> outputs, ReplaySummary& summary) {
  const wire::Topics& topics = monitor.topics();
  write_records(out, topics, t_s, messages, summary);
  std::vector<wire::OutMessage> more;
  for (Output* o : outputs) o->consume(messages, t_s, more);
  messages.clear();
  if (more.empty()) return;
  std::vector<wire::OutMessage> alarms;
  monitor.read_back(more, t_s, alarms);
  for (wire::OutMessage& m : alarms) more.push_back(std::move(m));
  write_records(out, topics, t_s, more, summary);
  std::vector<wire::OutMessage> again;
  for (Output* o : outputs) o->consume(more, t_s, again);
  if (!again.empty()) summary.notes.push_back(std::to_string(again.size()) + " answers to answers of outputs dropped");
}

}  // namespace

ReplaySummary replay_log(const config::MonitorConfig& config, std::istream& log, std::ostream& out,
                         std::span<Output* const> outputs) {
  ReplaySummary summary;
  InlinePredictor predictor;
  Monitor monitor(config, predictor);
  const wire::Topics& topics = monitor.topics();
  std::vector<wire::OutMessage> pending;
  for (wire::OutMessage& m : monitor.alarm_states()) pending.push_back(std::move(m));
  wire::LogReader reader(log);
  double clock_s = 0;
  bool started = false;
  for (;;) {
    const wire::LogLine line = reader.next();
    if (line.kind == wire::LogLine::Kind::kEnd) break;
    if (line.kind != wire::LogLine::Kind::kRecord) {
      ++summary.bad_lines;
      summary.notes.push_back(line.error);
      continue;
    }
    const double t = line.record.receive_time_s;
    if (!started) {
      started = true;
      clock_s = t;
      summary.first_t_s = t;
      write_out(out, monitor, clock_s, pending, outputs, summary);
    }
    // The clock never goes back, even if the log's receive times do.
    if (t > clock_s) clock_s = t;
    for (Output* o : outputs)
      for (const InboundCommand& c : o->take_commands())
        monitor.on_message(topics.full(std::string(wire::kCommandPath) + c.name), c.payload, clock_s, pending);
    monitor.tick(clock_s, pending);
    for (Output* o : outputs) o->tick(clock_s, pending);
    const bool retained = line.record.retain.value_or(false);
    bool served = false;
    if (const auto name = topics.command_name(line.record.topic); name && !retained)
      for (Output* o : outputs) served = served || o->command(*name, line.record.payload, clock_s, pending);
    if (!served) monitor.on_message(line.record.topic, line.record.payload, clock_s, pending, retained);
    write_out(out, monitor, clock_s, pending, outputs, summary);
    ++summary.records;
  }
  if (started) {
    // One last evaluation at the final message's time (later, every stream would be stale).
    monitor.tick(clock_s, pending);
    write_out(out, monitor, clock_s, pending, outputs, summary);
    summary.last_t_s = clock_s;
  }
  for (const wire::OutMessage& m : monitor.alarm_states()) {
    const nlohmann::json j = nlohmann::json::parse(m.payload, nullptr, false);
    if (!j.is_object() || !j.value("active", false)) continue;
    summary.active_alarms.push_back(j.value("type", std::string()) + "/" + j.value("subject", std::string()) +
                                    " " + j.value("severity", std::string()) + " " + j.value("state", std::string()));
  }
  return summary;
}

int run_replay(const config::MonitorConfig& config, const std::string& log_file, const std::string& out_file,
               std::string* error, std::span<Output* const> outputs) {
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
  const ReplaySummary s = replay_log(config, log, out, outputs);
  out.flush();
  for (const std::string& note : s.notes) std::fprintf(stderr, "%s: %s\n", log_file.c_str(), note.c_str());
  std::fprintf(stderr, "replayed %zu messages (%zu bad lines); %zu published, %zu alarm transitions\n",
               s.records, s.bad_lines, s.published, s.alarm_transitions);
  std::fprintf(stderr, "%.0f alarm transitions per hour of event time (%.1f min)\n", s.transitions_per_hour(),
               (s.last_t_s - s.first_t_s) / 60);
  std::fprintf(stderr, "active alarms at the end: %zu\n", s.active_alarms.size());
  for (const std::string& a : s.active_alarms) std::fprintf(stderr, "  %s\n", a.c_str());
  if (!out) {
    if (error) *error = "writing the output failed";
    return 1;
  }
  return 0;
}

}  // namespace catenary::service
