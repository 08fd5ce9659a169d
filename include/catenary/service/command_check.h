// Whether an operator command may act (docs/interface.md "Commands"): not a retained one, not
// one older than the configured age, and an ack or shelve only on the episode it names. Pure
// logic: the clock and the alarm's state come in as arguments.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "catenary/alarm/alarm_state.h"
#include "catenary/config/monitor_config.h"
#include "catenary/wire/command.h"

namespace catenary::service {

// What the pipeline knows about the alarm a command is for.
struct CommandTarget {
  const alarm::AlarmState* state = nullptr;  // null: no such alarm (the engine says so)
  // The id of the transition that began the alarm's current episode (became active), when
  // this run saw it; unknown after a restart, then only the state's last event id names it.
  std::optional<std::uint64_t> episode_first_id;
};

// Empty when the command may act at clock time now_s; else the reason it is refused.
std::string command_refusal(const wire::AlarmCommand& command, const CommandTarget& target, double now_s,
                            const config::CommandConfig& options);

}  // namespace catenary::service
