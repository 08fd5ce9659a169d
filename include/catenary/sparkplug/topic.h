// The Sparkplug B topic namespace (specification chapter "Topics and Messages"):
//   spBv1.0/<group_id>/<NBIRTH|NDEATH|NDATA|NCMD>/<edge_node_id>
//   spBv1.0/<group_id>/<DBIRTH|DDEATH|DDATA|DCMD>/<edge_node_id>/<device_id>
//   spBv1.0/STATE/<host_id>
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace catenary::sparkplug {

inline constexpr std::string_view kNamespace = "spBv1.0";

enum class MessageType {
  kNBirth, kNDeath, kNData, kNCmd,
  kDBirth, kDDeath, kDData, kDCmd,
  kState,
};

// "NBIRTH", ..., "STATE".
const char* message_type_name(MessageType type);
// True for the device-level types, whose topic carries a device id.
bool is_device_message(MessageType type);

struct Topic {
  MessageType type = MessageType::kNData;
  std::string group_id;      // empty for STATE
  std::string edge_node_id;  // empty for STATE
  std::string device_id;     // device-level types only
  std::string host_id;       // STATE only

  friend bool operator==(const Topic&, const Topic&) = default;
};

// "" when `id` may be a group, edge node, device or host id (non-empty UTF-8 without '+',
// '/' and '#'), else what is wrong with it.
std::string check_id(std::string_view id);

// The topic string of `topic` (its ids must pass check_id).
std::string format_topic(const Topic& topic);
Topic node_topic(MessageType type, std::string group_id, std::string edge_node_id);
Topic device_topic(MessageType type, std::string group_id, std::string edge_node_id,
                   std::string device_id);
std::string state_topic(std::string_view host_id);

// The parts of a topic, or nullopt with what is wrong: another namespace than spBv1.0, an
// unknown message type, a device id missing on a device message or present on a node one,
// an empty or invalid id, extra levels.
std::optional<Topic> parse_topic(std::string_view topic, std::string* error);

}  // namespace catenary::sparkplug
