#include "catenary/history/forecast_json.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

namespace catenary::history {

using nlohmann::json;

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

wire::ForecastPayload forecast_message(const Forecast& f, std::int64_t trip_id) {
  wire::ForecastPayload p;
  p.t_s = f.t_s;
  p.trip_id = trip_id;
  for (const RopeForecast& r : f.ropes) {
    wire::ForecastRopePayload w;
    w.rope = r.rope;
    w.trips_used = r.trips_used;
    w.b = r.b_now;
    w.b_per_trip = r.b_per_trip;
    w.b_per_trip_sigma = r.b_per_trip_sigma;
    w.b_per_hour = r.b_per_hour;
    if (const auto& res = r.resonance) {
      w.resonance_b = res->b;
      w.resonance = res->label;
      w.trips_to_resonance = res->trips;
      w.trips_to_resonance_sigma = res->trips_sigma;
      w.hours_to_resonance = res->hours;
      w.hours_to_resonance_sigma = res->hours_sigma;
    }
    if (const auto& lim = r.limit) {
      w.limit_b = lim->b;
      w.trips_to_limit = lim->trips;
      w.trips_to_limit_sigma = lim->trips_sigma;
      w.hours_to_limit = lim->hours;
    }
    if (!r.reason.empty()) w.reason = r.reason;
    p.ropes.push_back(std::move(w));
  }
  return p;
}

std::string forecast_payload(const Forecast& f, std::int64_t trip_id) {
  return wire::encode_forecast(forecast_message(f, trip_id));
}

double forecast_alarm_value(const RopeForecast& r) { return wire::forecast_alarm_value(forecast_message({0, {r}}, 0).ropes[0]); }

std::string forecast_alarm_detail(const RopeForecast& r) {
  return wire::forecast_alarm_detail(forecast_message({0, {r}}, 0).ropes[0]);
}

}  // namespace catenary::history
