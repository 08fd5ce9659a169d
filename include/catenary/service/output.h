// An output beside the native MQTT topics: Sparkplug B, the trip history, anything that
// consumes what the pipeline publishes. It is given every published message (it chooses by
// kind, wire/message.h) and may answer with messages of its own, which are published as the
// pipeline's are (e.g. the forecast after a trip), and with commands for the pipeline, which
// go through the same checks as those on cmd/<name> (e.g. an acknowledgement from SCADA).
// The daemon and `catenaryd --replay` drive outputs alike.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "catenary/wire/message.h"

namespace catenary::service {

// A command as it would arrive on cmd/<name> ("alarm/ack", {"alarm": ..., "by": ...}).
struct InboundCommand {
  std::string name;
  std::string payload;
};

class Output {
 public:
  virtual ~Output() = default;
  // For the log: "sparkplug", "history".
  virtual std::string_view name() const = 0;
  // The pipeline published `messages` at clock time now_s; messages to publish as well go to
  // `more`. Must not block: an output that does I/O that can stall keeps it off this path.
  virtual void consume(const std::vector<wire::OutMessage>& messages, double now_s,
                       std::vector<wire::OutMessage>& more) = 0;
  // A command on cmd/<name> that this output serves itself (e.g. history/baseline): true when
  // it took it, its reply (event/command) goes to `more`. Asked before the pipeline's own.
  virtual bool command(std::string_view name, std::string_view payload, double now_s,
                       std::vector<wire::OutMessage>& more) {
    (void)name;
    (void)payload;
    (void)now_s;
    (void)more;
    return false;
  }
  // Commands that arrived since the last call.
  virtual std::vector<InboundCommand> take_commands() { return {}; }
  // Periodic upkeep at clock time now_s (at least every publish interval).
  virtual void tick(double now_s, std::vector<wire::OutMessage>& more) {
    (void)now_s;
    (void)more;
  }
};

}  // namespace catenary::service
