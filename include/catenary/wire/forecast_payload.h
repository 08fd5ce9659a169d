// estimate/forecast (docs/interface.md, docs/history.md "Forecast"): per rope the trend of its
// share b over the recent trips and how many trips and hours until it reaches a resonance or
// the regulation's limit. The history computes it; this is only its JSON, both ways (the
// pipeline reads it back to evaluate the forecast/rope-<k> warnings).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace catenary::wire {

inline constexpr std::string_view kForecastPath = "estimate/forecast";

// One rope; nullopt is JSON null (not known, or not approaching).
struct ForecastRopePayload {
  int rope = 0;
  std::size_t trips_used = 0;
  std::optional<double> b, b_per_trip, b_per_trip_sigma, b_per_hour;  // -, 1/trip, 1/trip, 1/h
  std::optional<double> resonance_b;                                  // -
  std::optional<std::string> resonance;                               // "f1 = 2 x f_rot (empty)"
  std::optional<double> trips_to_resonance, trips_to_resonance_sigma; // trips
  std::optional<double> hours_to_resonance, hours_to_resonance_sigma; // h
  std::optional<double> limit_b, trips_to_limit, trips_to_limit_sigma, hours_to_limit;
  std::optional<std::string> reason;                                  // why a crossing is null
};

struct ForecastPayload {
  double t_s = 0;              // the newest trip's end, epoch s
  std::int64_t trip_id = 0;    // its id in the history
  std::vector<ForecastRopePayload> ropes;
};

std::string encode_forecast(const ForecastPayload& forecast);
// nullopt and `error` (what is wrong, by field) when the payload is not a forecast.
std::optional<ForecastPayload> decode_forecast(std::string_view payload, std::string* error);

// The forecast/rope-<k> warning's value: trips to resonance, or kNotApproachingTrips when the
// forecast sees none ahead (a finite value, so that an active warning clears); and its message.
inline constexpr double kNotApproachingTrips = 1e6;
double forecast_alarm_value(const ForecastRopePayload& rope);
std::string forecast_alarm_detail(const ForecastRopePayload& rope);

}  // namespace catenary::wire
