#include "catenary/wire/command.h"

#include <cmath>

#include "catenary/json/text.h"

namespace catenary::wire {

using nlohmann::json;

ParsedCommand parse_command(std::string_view name, std::string_view payload) {
  ParsedCommand out;
  auto refuse = [&](std::string why) {
    out.refusal = std::move(why);
    return out;
  };
  CommandVerb verb;
  if (name == "alarm/ack") verb = CommandVerb::kAck;
  else if (name == "alarm/shelve") verb = CommandVerb::kShelve;
  else if (name == "alarm/unshelve") verb = CommandVerb::kUnshelve;
  else return refuse("unknown command (known: alarm/ack, alarm/shelve, alarm/unshelve)");
  if (payload.size() > kMaxCommandBytes) return refuse("payload larger than 4096 bytes");
  const json doc = json::parse(payload, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return refuse("payload is not a JSON object");
  const auto alarm_it = doc.find("alarm");
  if (alarm_it == doc.end() || !alarm_it->is_string())
    return refuse("\"alarm\" must name the alarm as \"<type>/<subject>\"");
  std::string error;
  const auto id = alarm::parse_id(alarm_it->get<std::string>(), &error);
  if (!id) return refuse(error);
  out.alarm = id->text();
  AlarmCommand c;
  c.verb = verb;
  c.alarm = *id;
  if (const auto by = doc.find("by"); by != doc.end()) {
    if (!by->is_string() || by->get<std::string>().size() > kMaxOperatorNameBytes)
      return refuse("\"by\" must be a short string");
    c.by = by->get<std::string>();
  }
  auto finite_number = [&](const char* key, std::optional<double>& into) {
    const auto v = doc.find(key);
    if (v == doc.end()) return true;
    if (!v->is_number() || !std::isfinite(v->get<double>())) return false;
    into = v->get<double>();
    return true;
  };
  if (!finite_number("t", c.t_s)) return refuse("\"t\" must be the epoch time (s) the command was issued");
  if (verb != CommandVerb::kUnshelve) {
    if (!finite_number("since", c.since_s)) return refuse("\"since\" must be the episode's `since` (epoch s)");
    if (const auto ev = doc.find("event_id"); ev != doc.end()) {
      if (!ev->is_number_unsigned() || ev->get<std::uint64_t>() == 0)
        return refuse("\"event_id\" must be the id (an integer >= 1) of a transition of the episode");
      c.event_id = ev->get<std::uint64_t>();
    }
  }
  if (verb == CommandVerb::kShelve) {
    const auto d = doc.find("duration_s");
    if (d == doc.end() || !d->is_number() || !std::isfinite(d->get<double>()) || d->get<double>() <= 0)
      return refuse("\"duration_s\" must be a number of seconds > 0");
    c.duration_s = d->get<double>();
  }
  out.command = std::move(c);
  return out;
}

json command_accepted_json(std::string_view name, double t_s, const AlarmCommand& command) {
  return {{"command", std::string(name)}, {"t", catenary::json::number_or_null(t_s)}, {"ok", true},
          {"alarm", command.alarm.text()}, {"by", command.by}};
}

json command_refused_json(std::string_view name, double t_s, const std::string& alarm, const std::string& reason) {
  json j = {{"command", std::string(name)}, {"t", catenary::json::number_or_null(t_s)}, {"ok", false}, {"reason", reason}};
  if (!alarm.empty()) j["alarm"] = alarm;
  return j;
}

ParsedBaselineCommand parse_baseline_command(std::string_view payload) {
  ParsedBaselineCommand out;
  auto refuse = [&](std::string why) {
    out.refusal = std::move(why);
    return out;
  };
  if (payload.size() > kMaxCommandBytes) return refuse("payload larger than " + std::to_string(kMaxCommandBytes) + " bytes");
  const nlohmann::json doc = nlohmann::json::parse(payload, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return refuse("payload is not a JSON object");
  for (const auto& [key, value] : doc.items())
    if (key != "from_trip" && key != "to_trip" && key != "by")
      return refuse("unknown key \"" + key + "\" (known: from_trip, to_trip, by)");
  auto trip_id = [&](const char* key) -> std::optional<std::int64_t> {
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_number_integer() || it->get<std::int64_t>() < 1) return std::nullopt;
    return it->get<std::int64_t>();
  };
  BaselineCommand c;
  const auto from = trip_id("from_trip");
  if (!from) return refuse("\"from_trip\" must be a trip id (an integer >= 1)");
  c.from_trip = c.to_trip = *from;
  if (doc.contains("to_trip")) {
    const auto to = trip_id("to_trip");
    if (!to) return refuse("\"to_trip\" must be a trip id (an integer >= 1)");
    c.to_trip = *to;
  }
  if (c.to_trip < c.from_trip) return refuse("\"to_trip\" is before \"from_trip\"");
  if (const auto it = doc.find("by"); it != doc.end()) {
    if (!it->is_string() || it->get<std::string>().empty() || it->get<std::string>().size() > kMaxOperatorNameBytes)
      return refuse("\"by\" must be a short string (1.." + std::to_string(kMaxOperatorNameBytes) + " bytes)");
    c.by = it->get<std::string>();
  }
  out.command = std::move(c);
  return out;
}

}  // namespace catenary::wire
