#include "catenary/wire/forecast_payload.h"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace catenary::wire {

namespace {

using nlohmann::json;

json num(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }
json text(const std::optional<std::string>& v) { return v ? json(*v) : json(nullptr); }

// A number or null; false when the field is there with another type.
bool read_num(const json& j, const char* key, std::optional<double>& v, std::string* error) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return true;
  if (!it->is_number()) {
    if (error) *error = std::string("\"") + key + "\": expected a number or null";
    return false;
  }
  v = it->get<double>();
  return true;
}

bool read_text(const json& j, const char* key, std::optional<std::string>& v, std::string* error) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return true;
  if (!it->is_string()) {
    if (error) *error = std::string("\"") + key + "\": expected a string or null";
    return false;
  }
  v = it->get<std::string>();
  return true;
}

}  // namespace

std::string encode_forecast(const ForecastPayload& f) {
  json ropes = json::array();
  for (const ForecastRopePayload& r : f.ropes) {
    ropes.push_back({{"rope", r.rope},
                     {"trips_used", r.trips_used},
                     {"b", num(r.b)},
                     {"b_per_trip", num(r.b_per_trip)},
                     {"b_per_trip_sigma", num(r.b_per_trip_sigma)},
                     {"b_per_hour", num(r.b_per_hour)},
                     {"resonance_b", num(r.resonance_b)},
                     {"resonance", text(r.resonance)},
                     {"trips_to_resonance", num(r.trips_to_resonance)},
                     {"trips_to_resonance_sigma", num(r.trips_to_resonance_sigma)},
                     {"hours_to_resonance", num(r.hours_to_resonance)},
                     {"hours_to_resonance_sigma", num(r.hours_to_resonance_sigma)},
                     {"limit_b", num(r.limit_b)},
                     {"trips_to_limit", num(r.trips_to_limit)},
                     {"trips_to_limit_sigma", num(r.trips_to_limit_sigma)},
                     {"hours_to_limit", num(r.hours_to_limit)},
                     {"reason", text(r.reason)}});
  }
  const json doc = {{"t", num(f.t_s)}, {"trip_id", f.trip_id}, {"ropes", ropes}};
  return doc.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::optional<ForecastPayload> decode_forecast(std::string_view payload, std::string* error) {
  const json doc = json::parse(payload, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    if (error) *error = "not a JSON object";
    return std::nullopt;
  }
  ForecastPayload f;
  if (!doc.contains("t") || !doc["t"].is_number()) {
    if (error) *error = "\"t\": expected the newest trip's end (s)";
    return std::nullopt;
  }
  f.t_s = doc["t"].get<double>();
  if (doc.contains("trip_id") && doc["trip_id"].is_number_integer()) f.trip_id = doc["trip_id"].get<std::int64_t>();
  if (!doc.contains("ropes") || !doc["ropes"].is_array()) {
    if (error) *error = "\"ropes\": expected an array";
    return std::nullopt;
  }
  for (const json& j : doc["ropes"]) {
    ForecastRopePayload r;
    if (!j.is_object() || !j.contains("rope") || !j["rope"].is_number_integer() || j["rope"].get<int>() < 1) {
      if (error) *error = "\"ropes\": each entry needs \"rope\" (an integer >= 1)";
      return std::nullopt;
    }
    r.rope = j["rope"].get<int>();
    if (j.contains("trips_used") && j["trips_used"].is_number_unsigned()) r.trips_used = j["trips_used"].get<std::size_t>();
    const bool ok = read_num(j, "b", r.b, error) && read_num(j, "b_per_trip", r.b_per_trip, error) &&
                    read_num(j, "b_per_trip_sigma", r.b_per_trip_sigma, error) &&
                    read_num(j, "b_per_hour", r.b_per_hour, error) && read_num(j, "resonance_b", r.resonance_b, error) &&
                    read_text(j, "resonance", r.resonance, error) &&
                    read_num(j, "trips_to_resonance", r.trips_to_resonance, error) &&
                    read_num(j, "trips_to_resonance_sigma", r.trips_to_resonance_sigma, error) &&
                    read_num(j, "hours_to_resonance", r.hours_to_resonance, error) &&
                    read_num(j, "hours_to_resonance_sigma", r.hours_to_resonance_sigma, error) &&
                    read_num(j, "limit_b", r.limit_b, error) && read_num(j, "trips_to_limit", r.trips_to_limit, error) &&
                    read_num(j, "trips_to_limit_sigma", r.trips_to_limit_sigma, error) &&
                    read_num(j, "hours_to_limit", r.hours_to_limit, error) && read_text(j, "reason", r.reason, error);
    if (!ok) {
      if (error) *error = "rope " + std::to_string(r.rope) + ": " + *error;
      return std::nullopt;
    }
    f.ropes.push_back(std::move(r));
  }
  return f;
}

double forecast_alarm_value(const ForecastRopePayload& r) { return r.trips_to_resonance.value_or(kNotApproachingTrips); }

std::string forecast_alarm_detail(const ForecastRopePayload& r) {
  if (!r.trips_to_resonance)
    return "rope " + std::to_string(r.rope) + "#: " + r.reason.value_or("not approaching a resonance");
  char buf[256];
  std::snprintf(buf, sizeof buf, "rope %d#: b %.3f, %+.4f per trip; %s at b = %.3f in %.1f +- %.1f trips", r.rope,
                r.b.value_or(NAN), r.b_per_trip.value_or(NAN), r.resonance.value_or("a resonance").c_str(),
                r.resonance_b.value_or(NAN), *r.trips_to_resonance, r.trips_to_resonance_sigma.value_or(NAN));
  return buf;
}

}  // namespace catenary::wire
