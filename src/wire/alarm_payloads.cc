#include "catenary/wire/alarm_payloads.h"

#include "catenary/json/text.h"
#include "catenary/wire/topics.h"

namespace catenary::wire {

using Json = nlohmann::json;
using alarm::IsaState;
using json::dump_payload;
using json::number_or_null;
using json::string_or_null;

namespace {
void add_marks(Json& j, const alarm::AlarmMarks& m, bool with_hold_details) {
  j["degraded"] = string_or_null(m.degraded);
  j["held"] = m.held;
  if (!with_hold_details) return;
  j["held_since"] = number_or_null(m.held_since_s);
  j["held_reason"] = string_or_null(m.held_reason);
}
}  // namespace

Json state_json(const alarm::AlarmState& s, const alarm::AlarmMarks& marks) {
  Json j = Json::object();
  j["type"] = alarm::type_name(s.id.type);
  j["subject"] = s.id.subject;
  j["active"] = s.active;
  j["acked"] = s.acked;
  j["severity"] = alarm::severity_name(s.severity);
  j["value"] = number_or_null(s.value);
  j["limit"] = number_or_null(s.limit);
  j["unit"] = s.unit;
  j["since"] = number_or_null(s.since_s);
  j["message"] = s.message;
  j["state"] = alarm::isa_state_name(s.isa);
  j["shelved"] = s.shelved;
  j["shelved_until"] = number_or_null(s.shelved_until_s);
  j["shelved_by"] = string_or_null(s.shelved_by);
  j["suppressed"] = s.suppressed;
  j["suppressed_reason"] = string_or_null(s.suppressed_reason);
  j["acked_by"] = string_or_null(s.acked_by);
  j["updated"] = number_or_null(s.updated_s);
  j["event_id"] = s.last_event_id;
  j["changed"] = number_or_null(s.last_change_s);
  j["boolean"] = s.boolean;
  j["reason"] = string_or_null(s.reason);
  j["decided_value"] = number_or_null(s.decided_value);
  add_marks(j, marks, true);
  return j;
}

std::string state_payload(const alarm::AlarmState& s, const alarm::AlarmMarks& marks) {
  return dump_payload(state_json(s, marks));
}

Json transition_json(const alarm::AlarmTransition& t, const alarm::AlarmMarks& marks) {
  Json j = Json::object();
  j["id"] = t.event_id;
  j["type"] = alarm::type_name(t.id.type);
  j["subject"] = t.id.subject;
  j["topic"] = alarm_state_path(t.id);
  j["from"] = alarm::isa_state_name(t.from);
  j["to"] = alarm::isa_state_name(t.to);
  j["cause"] = alarm::cause_name(t.cause);
  j["by"] = string_or_null(t.who);
  j["active"] = t.to == IsaState::kUnackActive || t.to == IsaState::kAckActive;
  j["severity"] = alarm::severity_name(t.severity);
  j["from_severity"] = alarm::severity_name(t.from_severity);
  j["value"] = number_or_null(t.value);
  j["limit"] = number_or_null(t.limit);
  j["unit"] = t.unit;
  j["t"] = number_or_null(t.t_s);
  j["message"] = t.message;
  j["what"] = alarm::transition_kind(t.from, t.to, t.from_severity, t.severity, t.cause);
  j["boolean"] = t.boolean;
  j["reason"] = string_or_null(t.reason);
  j["decided_value"] = number_or_null(t.decided_value);
  j["decided_t"] = number_or_null(t.decided_t_s);
  add_marks(j, marks, false);
  return j;
}

std::string transition_payload(const alarm::AlarmTransition& t, const alarm::AlarmMarks& marks) {
  return dump_payload(transition_json(t, marks));
}

}  // namespace catenary::wire
