// The history as one output of the pipeline (docs/history.md): every message the pipeline
// publishes goes in; at the end of each trip the trip is written to the store, the retention
// applied, the commissioning baseline marked, and the forecast computed; what it has to
// publish comes out (estimate/forecast). The daemon (and `catenaryd --replay --history`) feeds
// it; cmd/history/baseline goes to command(). Time comes in with the messages.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/history/forecast.h"
#include "catenary/history/forecast_json.h"
#include "catenary/history/store.h"
#include "catenary/history/trip_recorder.h"
#include "catenary/wire/message.h"

namespace catenary::history {

struct HistoryOptions {
  std::string file;                // the database
  RetentionOptions retention;
  RecorderOptions recorder;
  ForecastOptions forecast;
  HoistFacts hoist;                // written to the store's settings at open
  int baseline_trips = 0;          // the first K trips after commissioning form the baseline (0: none)
  double forecast_warn_trips = 5;  // forecast/rope-<k> warns at or below this many trips
  std::string check() const;       // "" when consistent, else what is wrong
};

struct HistoryCounters {
  std::uint64_t trips_written = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t trips_dropped = 0;
};

class History {
 public:
  // Opens (creates) the store; nullptr and `error` naming the file or the option.
  static std::unique_ptr<History> open(const HistoryOptions& options, std::string* error);

  // One published message. Returns what the history publishes in turn (estimate/forecast
  // after a trip was written). A write failure is counted and kept in last_error().
  std::vector<wire::OutMessage> on_output(const wire::OutMessage& message);

  // cmd/history/baseline (payload as baseline.h); the reply for event/command.
  wire::OutMessage baseline_command(std::string_view payload, double now_s);

  // The forecast after the newest trip (nullopt before the first), and the values of the
  // forecast/rope-<k> alarms for it.
  const std::optional<Forecast>& forecast() const { return forecast_; }
  Store& store() { return *store_; }
  const HistoryCounters& counters() const { return counters_; }
  const std::string& last_error() const { return last_error_; }

 private:
  History() = default;
  void after_trip(std::int64_t id, double end_t_s, std::vector<wire::OutMessage>& out);

  HistoryOptions options_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<TripRecorder> recorder_;
  std::optional<Forecast> forecast_;
  HistoryCounters counters_;
  std::string last_error_;
};

// Settings keys of the store (units in the names).
namespace setting {
inline constexpr const char* kRopeDensity = "rope_density_kg_per_m";
inline constexpr const char* kCatenaryLength = "catenary_length_m";
inline constexpr const char* kWheelRadius = "wheel_radius_m";
inline constexpr const char* kImbalanceLimit = "imbalance_limit_pct";
inline constexpr const char* kMinExcitation = "min_excitation_mm";
inline constexpr const char* kWarnTrips = "forecast_warn_trips";
inline constexpr const char* kWindowTrips = "forecast_window_trips";
inline constexpr const char* kMinTrips = "forecast_min_trips";
inline constexpr const char* kBaselineTrips = "baseline_trips";
inline constexpr const char* kCommissioningDone = "baseline_commissioning_done";
}  // namespace setting

// The hoist facts as stored in the settings (nullopt when a key is missing).
std::optional<HoistFacts> stored_hoist_facts(Store& store);
// The forecast options as stored (the defaults for what is missing).
ForecastOptions stored_forecast_options(Store& store);

}  // namespace catenary::history
