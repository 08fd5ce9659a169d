#include "catenary/service/command_check.h"

#include <cmath>

#include <fmt/format.h>

namespace catenary::service {

namespace {

bool is_active(alarm::IsaState s) { return s == alarm::IsaState::kUnackActive || s == alarm::IsaState::kAckActive; }

// An episode lasts from becoming active to the acknowledgement of its return to normal:
// active, or rtn_unack (its `since` is kept until then).
bool in_episode(const alarm::AlarmState& s) { return is_active(s.isa) || s.isa == alarm::IsaState::kRtnUnack; }

}  // namespace

std::string command_refusal(const wire::AlarmCommand& c, const CommandTarget& target, double now_s,
                            const config::CommandConfig& options) {
  const bool episodic = c.verb != wire::CommandVerb::kUnshelve;
  if (options.strict && !c.t_s) return "the command carries no \"t\" (the time it was issued), which is required here";
  if (c.t_s && options.max_age_s > 0 && std::abs(now_s - *c.t_s) > options.max_age_s)
    return fmt::format("the command was issued at t = {:.3f}, {:.0f} s {} the service's clock, more than the {:.0f} s "
                       "allowed (commands.max_age_s): it may mean another episode; send it again",
                       *c.t_s, std::abs(now_s - *c.t_s), *c.t_s < now_s ? "before" : "after", options.max_age_s);
  if (!episodic || !target.state) return {};
  const alarm::AlarmState& s = *target.state;
  if (!c.event_id && !c.since_s) {
    if (options.strict)
      return "an " + std::string(c.verb == wire::CommandVerb::kAck ? "ack" : "shelve") +
             " must name the episode it means (\"event_id\" of one of its transitions, or its \"since\")";
    return {};
  }
  if (!in_episode(s))
    return fmt::format("the command names an episode of {}, but the alarm is {} now: that episode has ended",
                       s.id.text(), alarm::isa_state_name(s.isa));
  if (c.since_s) {
    // `since` is published with a microsecond's precision at most.
    if (!s.since_s || std::abs(*s.since_s - *c.since_s) > 1e-3)
      return fmt::format("the command names the episode since {:.3f}, but the current episode of {} began at {}",
                         *c.since_s, s.id.text(), s.since_s ? fmt::format("{:.3f}", *s.since_s) : "an unknown time");
  }
  if (c.event_id) {
    const std::uint64_t first = target.episode_first_id.value_or(s.last_event_id);
    if (*c.event_id < first || *c.event_id > s.last_event_id)
      return fmt::format("the command names event {}, which is not a transition of the current episode of {} "
                         "(events {}..{})",
                         *c.event_id, s.id.text(), first, s.last_event_id);
  }
  return {};
}

}  // namespace catenary::service
