// The command protocol (docs/interface.md "Commands"): what arrives on cmd/<name> and what
// the reply on event/command says. Parsing only: acting on a command is the pipeline's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "catenary/alarm/alarm_id.h"

namespace catenary::wire {

// Larger command payloads are refused unread.
inline constexpr std::size_t kMaxCommandBytes = 4096;
// "by" names the operator; longer names are refused.
inline constexpr std::size_t kMaxOperatorNameBytes = 64;

enum class CommandVerb { kAck, kShelve, kUnshelve };

// cmd/alarm/ack {"alarm": "<type>/<subject>", "by": "name"}
// cmd/alarm/shelve {"alarm", "duration_s": s > 0, "by"}
// cmd/alarm/unshelve {"alarm", "by"}
// Each may carry "t" (epoch s it was issued); ack and shelve may name the episode they mean,
// "event_id" (the id of one of its transitions) or "since" (its `since`).
struct AlarmCommand {
  CommandVerb verb = CommandVerb::kAck;
  alarm::AlarmId alarm;
  std::string by = "operator";        // when "by" is absent
  double duration_s = 0;              // shelve only
  std::optional<double> t_s;          // when it was issued
  std::optional<std::uint64_t> event_id;  // the episode named by a transition's id
  std::optional<double> since_s;          // ... or by its `since`
};

// A command, or why it is refused (`refusal`); `alarm` holds the alarm's text once it was
// understood, for the reply.
struct ParsedCommand {
  std::optional<AlarmCommand> command;
  std::string refusal;
  std::string alarm;
};

// cmd/history/baseline {"from_trip": id, "to_trip": id (default from_trip), "by": "name"}:
// the stored trips from_trip..to_trip become the history's baseline (docs/history.md).
inline constexpr std::string_view kBaselineCommand = "history/baseline";
struct BaselineCommand {
  std::int64_t from_trip = 0;
  std::int64_t to_trip = 0;
  std::string by = "operator";
};
struct ParsedBaselineCommand {
  std::optional<BaselineCommand> command;
  std::string refusal;
};
ParsedBaselineCommand parse_baseline_command(std::string_view payload);

// `name` is the topic below cmd/ ("alarm/ack").
ParsedCommand parse_command(std::string_view name, std::string_view payload);

// event/command: {"command", "t", "ok": true, "alarm", "by"} for an accepted command;
// {"command", "t", "ok": false, "reason"[, "alarm"]} for a refused one.
nlohmann::json command_accepted_json(std::string_view name, double t_s, const AlarmCommand& command);
nlohmann::json command_refused_json(std::string_view name, double t_s, const std::string& alarm,
                                    const std::string& reason);

}  // namespace catenary::wire
