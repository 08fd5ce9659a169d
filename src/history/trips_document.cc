#include "catenary/history/trips_document.h"

#include <algorithm>
#include <cmath>

#include "catenary/history/baseline.h"
#include "catenary/history/forecast_json.h"
#include "catenary/history/history.h"

namespace catenary::history {

namespace {

using nlohmann::json;

json num(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }

// One trip as the view plots it: per rope b (and its band), f1, margin, amplitudes and the
// difference with the baseline fingerprint; per groove a_2 and the deflection against its
// limit.
json trip_json(const TripRecord& t, const Fingerprint& base) {
  const Comparison cmp = compare(t, base);
  json ropes = json::array();
  for (const RopeRecord& r : t.ropes) {
    json d_b = nullptr;
    for (const RopeDifference& d : cmp.ropes)
      if (d.rope == r.rope) d_b = num(d.b);
    ropes.push_back({{"rope", r.rope}, {"b_mean", num(r.b_mean)}, {"b_min", num(r.b_min)}, {"b_max", num(r.b_max)},
                     {"tension_mean_n", num(r.tension_mean_n)}, {"f1_hz", num(r.f1_hz)},
                     {"resonance_margin_pct", num(r.resonance_margin_pct)}, {"predicted_max_mm", num(r.predicted_max_mm)},
                     {"measured_max_mm", num(r.measured_max_mm)}, {"d_b", base.empty() ? json(nullptr) : d_b}});
  }
  json grooves = json::array();
  for (const WheelRecord& w : t.wheels) {
    std::optional<double> a2;
    for (const HarmonicRecord& h : t.harmonics)
      if (h.wheel == w.wheel && h.order == 2) a2 = h.amplitude_mm;
    grooves.push_back({{"wheel", w.wheel}, {"a2_mm", num(a2)}, {"deflection_mm", num(w.deflection_mm)},
                       {"limit_mm", num(w.limit_mm)}});
  }
  json alarms = json::array();
  for (const AlarmEventRecord& a : t.alarms)
    if (a.to == "unack_active" && a.cause == "condition") alarms.push_back(a.type + "/" + a.subject);
  return {{"id", t.id},
          {"start_t", t.trip.start_t_s},
          {"end_t", t.trip.end_t_s},
          {"direction", t.trip.direction ? json(*t.trip.direction) : json(nullptr)},
          {"load", t.trip.load ? json(*t.trip.load) : json(nullptr)},
          {"cruise_speed_m_per_s", num(t.trip.cruise_speed_m_per_s)},
          {"distance_m", num(t.trip.distance_m)},
          {"mean_tension_n", num(t.mean_tension_n)},
          {"ropes", ropes},
          {"grooves", grooves},
          {"alarms_raised", alarms}};
}

}  // namespace

json trips_document(Store& store, int limit) {
  const std::vector<TripRecord> recent = store.recent_trips(static_cast<std::size_t>(std::max(limit, 1)));
  std::vector<TripRecord> baseline_trips;
  json baseline = json::array();
  for (const BaselineMark& m : store.baseline()) {
    baseline.push_back(m.trip_id);
    if (auto t = store.trip(m.trip_id)) baseline_trips.push_back(std::move(*t));
  }
  const Fingerprint base = fingerprint(baseline_trips);
  json out_trips = json::array();
  for (const TripRecord& t : recent) out_trips.push_back(trip_json(t, base));
  // The forecast as the daemon computed it after the newest trip: the stored hoist facts
  // and options over the newest window of trips.
  json forecast_doc = nullptr;
  if (const auto hoist = stored_hoist_facts(store); hoist && !recent.empty()) {
    const ForecastOptions options = stored_forecast_options(store);
    const ForecastInputs in = forecast_inputs(store.recent_trips(options.window_trips), *hoist);
    if (in.model.check().empty())
      forecast_doc = json::parse(forecast_payload(history::forecast(in.ropes, in.model, options), recent.back().id));
  }
  return {{"available", true},
          {"trips", out_trips},
          {"baseline", baseline},
          {"forecast", forecast_doc},
          {"warn_trips", num(store.setting_number(setting::kWarnTrips))}};
}

}  // namespace catenary::history
