#include "catenary/sparkplug/topic.h"

#include <array>
#include <vector>

namespace catenary::sparkplug {

namespace {

constexpr std::array<std::pair<std::string_view, MessageType>, 8> kVerbs = {{
    {"NBIRTH", MessageType::kNBirth}, {"NDEATH", MessageType::kNDeath},
    {"NDATA", MessageType::kNData},   {"NCMD", MessageType::kNCmd},
    {"DBIRTH", MessageType::kDBirth}, {"DDEATH", MessageType::kDDeath},
    {"DDATA", MessageType::kDData},   {"DCMD", MessageType::kDCmd},
}};

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (;;) {
    const size_t slash = s.find('/', start);
    parts.push_back(s.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start));
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  return parts;
}

// Well-formed UTF-8 (no overlongs, surrogates or code points above U+10FFFF).
bool valid_utf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = 0;
    unsigned cp = 0;
    if (c < 0x80) { ++i; continue; }
    if (c >= 0xc2 && c <= 0xdf) n = 1, cp = c & 0x1f;
    else if (c >= 0xe0 && c <= 0xef) n = 2, cp = c & 0x0f;
    else if (c >= 0xf0 && c <= 0xf4) n = 3, cp = c & 0x07;
    else return false;
    if (i + n >= s.size()) return false;  // truncated sequence
    for (size_t k = 1; k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3f);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
        (cp >= 0xd800 && cp <= 0xdfff))
      return false;
    i += n + 1;
  }
  return true;
}

}  // namespace

const char* message_type_name(MessageType type) {
  for (const auto& [name, t] : kVerbs)
    if (t == type) return name.data();
  return "STATE";
}

bool is_device_message(MessageType type) {
  return type == MessageType::kDBirth || type == MessageType::kDDeath ||
         type == MessageType::kDData || type == MessageType::kDCmd;
}

std::string check_id(std::string_view id) {
  if (id.empty()) return "is empty";
  for (char c : id)
    if (c == '+' || c == '/' || c == '#')
      return std::string("contains '") + c + "' (reserved in MQTT topics)";
  if (!valid_utf8(id)) return "is not valid UTF-8";
  return "";
}

std::string format_topic(const Topic& t) {
  std::string out(kNamespace);
  if (t.type == MessageType::kState) return out + "/STATE/" + t.host_id;
  out += "/" + t.group_id + "/" + message_type_name(t.type) + "/" + t.edge_node_id;
  if (is_device_message(t.type)) out += "/" + t.device_id;
  return out;
}

Topic node_topic(MessageType type, std::string group_id, std::string edge_node_id) {
  Topic t;
  t.type = type;
  t.group_id = std::move(group_id);
  t.edge_node_id = std::move(edge_node_id);
  return t;
}

Topic device_topic(MessageType type, std::string group_id, std::string edge_node_id, std::string device_id) {
  Topic t = node_topic(type, std::move(group_id), std::move(edge_node_id));
  t.device_id = std::move(device_id);
  return t;
}

std::string state_topic(std::string_view host_id) {
  return std::string(kNamespace) + "/STATE/" + std::string(host_id);
}

std::optional<Topic> parse_topic(std::string_view topic, std::string* error) {
  auto fail = [&](std::string why) -> std::optional<Topic> {
    if (error) *error = "topic \"" + std::string(topic.substr(0, 200)) + "\": " + why;
    return std::nullopt;
  };
  const auto parts = split(topic);
  if (parts[0] != kNamespace)
    return fail("not in the Sparkplug B namespace (the first level must be \"spBv1.0\")");
  if (parts.size() >= 2 && parts[1] == "STATE") {
    if (parts.size() != 3) return fail("a STATE topic is spBv1.0/STATE/<host_id>");
    if (std::string why = check_id(parts[2]); !why.empty()) return fail("the host id " + why);
    Topic t;
    t.type = MessageType::kState;
    t.host_id = std::string(parts[2]);
    return t;
  }
  if (parts.size() < 4)
    return fail("expected spBv1.0/<group_id>/<message type>/<edge_node_id>[/<device_id>]");
  Topic t;
  bool known = false;
  for (const auto& [name, type] : kVerbs)
    if (parts[2] == name) t.type = type, known = true;
  if (!known)
    return fail("unknown message type \"" + std::string(parts[2].substr(0, 40)) +
                "\" (NBIRTH, NDEATH, NDATA, NCMD, DBIRTH, DDEATH, DDATA, DCMD)");
  const size_t want = is_device_message(t.type) ? 5 : 4;
  if (parts.size() != want)
    return fail(std::string(message_type_name(t.type)) +
                (want == 5 ? " needs a device id: spBv1.0/<group_id>/" : " has no device id: spBv1.0/<group_id>/") +
                message_type_name(t.type) + (want == 5 ? "/<edge_node_id>/<device_id>" : "/<edge_node_id>"));
  if (std::string why = check_id(parts[1]); !why.empty()) return fail("the group id " + why);
  if (std::string why = check_id(parts[3]); !why.empty()) return fail("the edge node id " + why);
  t.group_id = std::string(parts[1]);
  t.edge_node_id = std::string(parts[3]);
  if (want == 5) {
    if (std::string why = check_id(parts[4]); !why.empty()) return fail("the device id " + why);
    t.device_id = std::string(parts[4]);
  }
  return t;
}

}  // namespace catenary::sparkplug
