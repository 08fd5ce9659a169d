#include "catenary/wire/origin.h"

#include <nlohmann/json.hpp>

namespace catenary::wire {

bool carries_origin(Kind kind) {
  switch (kind) {
    case Kind::kAlarmEvent:
    case Kind::kAlarmState:
    case Kind::kReply:
    case Kind::kTrip: return true;
    case Kind::kStatus:
    case Kind::kEstimate:
    case Kind::kPrediction:
    case Kind::kHistory: return false;
  }
  return false;
}

// Appended as text before the closing brace rather than parsed and written again: the
// members already there keep their bytes (numbers, order).
std::string with_origin(std::string_view payload, const Origin& origin) {
  std::string out(payload);
  if (origin.installation_id.empty()) return out;
  while (!out.empty() && (out.back() == ' ' || out.back() == '\n')) out.pop_back();
  if (out.size() < 2 || out.front() != '{' || out.back() != '}') return std::string(payload);
  const std::string key = "\"" + std::string(kInstallationIdField) + "\"";
  out.pop_back();
  std::size_t last = out.find_last_not_of(' ');
  const bool empty_object = last != std::string::npos && out[last] == '{';
  out += empty_object ? "" : ", ";
  // The id is hex digits only (no escaping needed); dumped through nlohmann all the same so
  // that a malformed one can never break the JSON.
  out += key + ": " + nlohmann::json(origin.installation_id).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out += ", \"" + std::string(kRunField) + "\": " + std::to_string(origin.run) + "}";
  return out;
}

void stamp_origin(OutMessage& m, const Origin& origin) {
  if (carries_origin(m.kind)) m.payload = with_origin(m.payload, origin);
}

}  // namespace catenary::wire
