#include "catenary/alarm/state_file_json.h"

#include <cmath>

#include "catenary/json/text.h"

namespace catenary::alarm {

using Json = nlohmann::json;
using json::number_or_null;

namespace {
constexpr const char* kFormat = "catenaryd-alarm-state";
constexpr int kVersion = 1;

Json record_json(const AlarmRecord& r) {
  const AlarmState& s = r.state;
  const ConditionTracker& t = r.tracker;
  Json state = {
      {"state", isa_state_name(s.isa)},
      {"value", number_or_null(s.value)},
      {"since", number_or_null(s.since_s)},
      {"message", s.message},
      {"shelved", s.shelved},
      {"shelved_until", number_or_null(s.shelved_until_s)},
      {"shelved_by", s.shelved_by},
      {"suppressed", s.suppressed},
      {"suppressed_reason", s.suppressed_reason},
      {"acked_by", s.acked_by},
      {"updated", number_or_null(s.updated_s)},
      {"event_id", s.last_event_id},
      {"changed", number_or_null(s.last_change_s)},
      {"reason", s.reason},
      {"decided_value", number_or_null(s.decided_value)},
  };
  Json tracker = {
      {"condition", severity_name(t.condition)},
      {"debounced", severity_name(t.debounced)},
      {"pending_since", number_or_null(t.pending_since_s)},
      {"active_since", number_or_null(t.active_since_s)},
      {"last_t", number_or_null(t.last_t_s)},
      {"detail", t.detail},
      {"level_value", number_or_null(t.level_value)},
      {"level_since", number_or_null(t.level_since_s)},
  };
  return {{"type", type_name(s.id.type)}, {"subject", s.id.subject}, {"state", state},
          {"tracker", tracker}};
}

// A number or null (absent counts as null); anything else is a problem.
std::optional<double> nullable_number(json::ObjectReader& r, const std::string& key) {
  const nlohmann::json* v = r.value(key);
  if (!v || v->is_null()) return std::nullopt;
  if (!v->is_number() || !std::isfinite(v->get<double>())) {
    r.problems().add(r.key_path(key), "expected a number or null, found " + json::describe_found(*v));
    return std::nullopt;
  }
  return v->get<double>();
}

std::optional<std::uint64_t> unsigned_number(json::ObjectReader& r, const std::string& key) {
  const nlohmann::json* v = r.value(key);
  if (!v) {
    if (r.valid()) r.problems().add(r.key_path(key), "missing (required)");
    return std::nullopt;
  }
  if (!v->is_number_unsigned()) {
    r.problems().add(r.key_path(key), "expected an integer >= 0, found " + json::describe_found(*v));
    return std::nullopt;
  }
  return v->get<std::uint64_t>();
}

std::vector<std::string> names(std::initializer_list<const char*> list) {
  return {list.begin(), list.end()};
}

std::optional<Severity> severity_of(json::ObjectReader& r, const std::string& key) {
  const auto s = r.choice(key, names({"none", "warning", "alarm", "critical"}));
  return s ? parse_severity(*s) : std::nullopt;
}

std::optional<AlarmRecord> read_record(const nlohmann::json& doc, const std::string& path,
                                       json::Problems& problems) {
  const size_t before = problems.list().size();
  AlarmRecord rec;
  json::ObjectReader top(doc, path, problems);
  const auto type_text = top.string("type");
  const auto subject = top.string("subject");
  if (type_text) {
    if (const auto type = parse_type(*type_text)) rec.state.id.type = *type;
    else problems.add(top.key_path("type"), "unknown alarm type \"" + *type_text + "\"");
  }
  rec.state.id.subject = subject.value_or("");
  if (type_text && subject && problems.list().size() == before) {
    if (std::string why = check_subject(rec.state.id); !why.empty())
      problems.add(top.key_path("subject"), why);
  }

  json::ObjectReader st = top.object("state");
  AlarmState& s = rec.state;
  if (const auto isa = st.choice("state", names({"normal", "unack_active", "ack_active",
                                                 "rtn_unack", "shelved", "suppressed"})))
    s.isa = *parse_isa_state(*isa);
  s.value = nullable_number(st, "value");
  s.since_s = nullable_number(st, "since");
  s.message = st.string("message", false).value_or("");
  s.shelved = st.boolean("shelved").value_or(false);
  s.shelved_until_s = nullable_number(st, "shelved_until");
  s.shelved_by = st.string("shelved_by", false).value_or("");
  s.suppressed = st.boolean("suppressed").value_or(false);
  s.suppressed_reason = st.string("suppressed_reason", false).value_or("");
  s.acked_by = st.string("acked_by", false).value_or("");
  s.updated_s = nullable_number(st, "updated");
  s.last_event_id = unsigned_number(st, "event_id").value_or(0);
  s.last_change_s = nullable_number(st, "changed");
  s.reason = st.string("reason", false).value_or("");  // absent in older files
  s.decided_value = nullable_number(st, "decided_value");
  st.finish();
  if (s.shelved && !s.shelved_until_s)
    problems.add(st.key_path("shelved_until"), "a shelved alarm needs the shelf's end time");

  json::ObjectReader tr = top.object("tracker");
  ConditionTracker& t = rec.tracker;
  t.condition = severity_of(tr, "condition").value_or(Severity::kNone);
  t.debounced = severity_of(tr, "debounced").value_or(Severity::kNone);
  t.pending_since_s = nullable_number(tr, "pending_since");
  t.active_since_s = nullable_number(tr, "active_since");
  t.last_t_s = nullable_number(tr, "last_t");
  t.detail = tr.string("detail", false).value_or("");
  t.level_value = nullable_number(tr, "level_value");
  t.level_since_s = nullable_number(tr, "level_since");
  tr.finish();
  top.finish();
  if (problems.list().size() != before) return std::nullopt;
  return rec;
}
}  // namespace

Json snapshot_json(const EngineSnapshot& s) {
  Json alarms = Json::array();
  for (const AlarmRecord& r : s.alarms) alarms.push_back(record_json(r));
  return {{"format", kFormat}, {"version", kVersion}, {"next_event_id", s.next_event_id},
          {"alarms", alarms}};
}

std::optional<EngineSnapshot> read_snapshot(const Json& doc, json::Problems& problems) {
  const size_t before = problems.list().size();
  EngineSnapshot out;
  json::ObjectReader top(doc, "", problems);
  top.choice("format", {kFormat});
  top.integer("version", kVersion, kVersion);
  out.next_event_id = unsigned_number(top, "next_event_id").value_or(1);
  if (const Json* alarms = top.array("alarms")) {
    for (size_t i = 0; i < alarms->size(); ++i) {
      if (auto rec = read_record((*alarms)[i], "/alarms/" + std::to_string(i), problems))
        out.alarms.push_back(std::move(*rec));
    }
  }
  top.finish();
  if (problems.list().size() != before) return std::nullopt;
  return out;
}

}  // namespace catenary::alarm
