#include "catenary/history/forecast_json.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

namespace catenary::history {

using nlohmann::json;

namespace {

json num(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }

}  // namespace

ForecastInputs forecast_inputs(const std::vector<TripRecord>& trips, const HoistFacts& hoist) {
  ForecastInputs in;
  in.model.density_kg_per_m = hoist.rope_density_kg_per_m;
  in.model.length_m = hoist.catenary_length_m;
  in.model.wheel_radius_m = hoist.wheel_radius_m;
  in.model.limit_pct = hoist.imbalance_limit_pct;
  std::map<int, RopeInput> ropes;
  std::map<std::string, OperatingPoint> points;
  for (const TripRecord& t : trips) {
    for (const RopeRecord& r : t.ropes) {
      RopeInput& ri = ropes[r.rope];
      ri.rope = r.rope;
      if (r.b_mean) ri.points.push_back({static_cast<double>(t.id), t.trip.end_t_s, *r.b_mean});
    }
    if (t.mean_tension_n && t.trip.cruise_speed_m_per_s && *t.mean_tension_n > 0 && *t.trip.cruise_speed_m_per_s > 0) {
      const std::string label = t.trip.load.value_or("load unknown");
      points[label] = {label, *t.mean_tension_n, *t.trip.cruise_speed_m_per_s};
    }
  }
  // Present harmonics: the newest trip with any harmonic of the rope's sheave or the drum.
  for (auto& [k, ri] : ropes) {
    const std::string sheave = "sheave-" + std::to_string(k);
    for (auto t = trips.rbegin(); t != trips.rend(); ++t) {
      std::set<int> present;
      bool any = false;
      for (const HarmonicRecord& h : t->harmonics) {
        if (h.wheel != sheave && h.wheel != "drum") continue;
        any = true;
        if (h.amplitude_mm >= hoist.min_excitation_mm) present.insert(h.order);
      }
      if (any) {
        ri.present_harmonics.assign(present.begin(), present.end());
        break;
      }
    }
    in.ropes.push_back(ri);
  }
  for (const auto& [label, p] : points) in.model.points.push_back(p);
  return in;
}

std::string forecast_payload(const Forecast& f, std::int64_t trip_id) {
  json ropes = json::array();
  for (const RopeForecast& r : f.ropes) {
    json j = {{"rope", r.rope}, {"trips_used", r.trips_used}, {"b", num(r.b_now)}, {"b_per_trip", num(r.b_per_trip)},
              {"b_per_trip_sigma", num(r.b_per_trip_sigma)}, {"b_per_hour", num(r.b_per_hour)}};
    const auto& res = r.resonance;
    j["resonance_b"] = res ? json(res->b) : json(nullptr);
    j["resonance"] = res ? json(res->label) : json(nullptr);
    j["trips_to_resonance"] = res ? json(res->trips) : json(nullptr);
    j["trips_to_resonance_sigma"] = res ? json(res->trips_sigma) : json(nullptr);
    j["hours_to_resonance"] = res ? num(res->hours) : json(nullptr);
    j["hours_to_resonance_sigma"] = res ? num(res->hours_sigma) : json(nullptr);
    const auto& lim = r.limit;
    j["limit_b"] = lim ? json(lim->b) : json(nullptr);
    j["trips_to_limit"] = lim ? json(lim->trips) : json(nullptr);
    j["trips_to_limit_sigma"] = lim ? json(lim->trips_sigma) : json(nullptr);
    j["hours_to_limit"] = lim ? num(lim->hours) : json(nullptr);
    j["reason"] = r.reason.empty() ? json(nullptr) : json(r.reason);
    ropes.push_back(j);
  }
  const json doc = {{"t", num(f.t_s)}, {"trip_id", trip_id}, {"ropes", ropes}};
  return doc.dump(-1, ' ', false, json::error_handler_t::replace);
}

alarm::AlarmRule forecast_rule(int rope, double warn_trips) {
  alarm::AlarmRule r;
  r.id = alarm::forecast_id(rope);
  r.description = "rope " + std::to_string(rope) + "# forecast to reach resonance";
  r.unit = "trips";
  r.direction = alarm::LimitDirection::kLow;
  r.warning = warn_trips;
  r.deadband = 0.5;
  return r;
}

double forecast_alarm_value(const RopeForecast& r) { return r.resonance ? r.resonance->trips : kNotApproachingTrips; }

std::string forecast_alarm_detail(const RopeForecast& r) {
  if (!r.resonance) return "rope " + std::to_string(r.rope) + "#: " + (r.reason.empty() ? "not approaching" : r.reason);
  char buf[200];
  std::snprintf(buf, sizeof buf, "rope %d#: b %.3f, %+.4f per trip; %s at b = %.3f in %.1f +- %.1f trips", r.rope,
                r.b_now.value_or(NAN), r.b_per_trip.value_or(NAN), r.resonance->label.c_str(), r.resonance->b,
                r.resonance->trips, r.resonance->trips_sigma);
  return buf;
}

}  // namespace catenary::history
