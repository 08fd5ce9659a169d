// From stored trips to the forecast, and the forecast as the estimate/forecast payload and as
// the values of the forecast/rope-<k> alarms (docs/history.md, "Forecast"). Pure.
#pragma once

#include <string>
#include <vector>

#include "catenary/alarm/alarm_id.h"
#include "catenary/alarm/alarm_rule.h"
#include "catenary/history/forecast.h"
#include "catenary/history/trip_record.h"

namespace catenary::history {

// The hoist facts the forecast needs (kept in the store's settings, so that the report can
// forecast from the file alone).
struct HoistFacts {
  double rope_density_kg_per_m = 0;
  double catenary_length_m = 0;
  double wheel_radius_m = 0;
  double imbalance_limit_pct = 10;
  double min_excitation_mm = 0.1;   // a harmonic counts as present above this
};

// The forecast's inputs from trips (ascending): per rope its b_mean per trip (trip = id); the
// harmonics present at its sheave or the drum in the newest trip that has them; one operating
// point per load state from the newest trip of that load with a mean tension and a speed.
struct ForecastInputs {
  std::vector<RopeInput> ropes;
  ForecastModel model;
};
ForecastInputs forecast_inputs(const std::vector<TripRecord>& trips, const HoistFacts& hoist);

// The estimate/forecast payload: {"t", "trip_id", "ropes": [{"rope", "trips_used", "b",
// "b_per_trip", "b_per_trip_sigma", "b_per_hour", "resonance_b", "resonance",
// "trips_to_resonance", "trips_to_resonance_sigma", "hours_to_resonance",
// "hours_to_resonance_sigma", "limit_b", "trips_to_limit", "trips_to_limit_sigma",
// "hours_to_limit", "reason"}]}; null where not known.
std::string forecast_payload(const Forecast& forecast, std::int64_t trip_id);

// The forecast/rope-<k> alarm: a low alarm on the trips to resonance ("trips"), a warning at
// or below warn_trips (deadband half a trip, meaningful in every operating state: it is
// evaluated once per trip, at its end).
alarm::AlarmRule forecast_rule(int rope, double warn_trips);
// Its value for a rope: trips to resonance, or kNotApproachingTrips when the forecast has
// none (a finite value, so that an active warning clears).
inline constexpr double kNotApproachingTrips = 1e6;
double forecast_alarm_value(const RopeForecast& rope);
std::string forecast_alarm_detail(const RopeForecast& rope);

}  // namespace catenary::history
