// From stored trips to the forecast, and the forecast as the estimate/forecast payload and as
// the values of the forecast/rope-<k> alarms (docs/history.md, "Forecast"). Pure.
#pragma once

#include <string>
#include <vector>

#include "catenary/history/forecast.h"
#include "catenary/history/trip_record.h"
#include "catenary/wire/forecast_payload.h"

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

// The forecast as the estimate/forecast payload (wire/forecast_payload.h); null where not known.
wire::ForecastPayload forecast_message(const Forecast& forecast, std::int64_t trip_id);
std::string forecast_payload(const Forecast& forecast, std::int64_t trip_id);

// The forecast/rope-<k> warning (a low alarm on the trips to resonance, unit "trips"; the
// daemon's rule comes from the configuration, history.forecast_warn_trips): its value for a
// rope (wire::kNotApproachingTrips when none is ahead) and its message.
using wire::kNotApproachingTrips;
double forecast_alarm_value(const RopeForecast& rope);
std::string forecast_alarm_detail(const RopeForecast& rope);

}  // namespace catenary::history
