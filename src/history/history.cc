#include "catenary/history/history.h"

#include "catenary/history/baseline.h"
#include "catenary/history/trips_document.h"
#include "catenary/wire/topics.h"

namespace catenary::history {

std::string HistoryOptions::check() const {
  if (file.empty()) return "history file: missing";
  if (auto why = retention.check(); !why.empty()) return why;
  if (auto why = recorder.check(); !why.empty()) return why;
  if (auto why = forecast.check(); !why.empty()) return why;
  if (baseline_trips < 0 || baseline_trips > 1000) return "baseline_trips: expected 0..1000";
  if (!(forecast_warn_trips > 0 && forecast_warn_trips < 1e5)) return "forecast_warn_trips: expected a number of trips > 0";
  ForecastModel m;
  m.density_kg_per_m = hoist.rope_density_kg_per_m;
  m.length_m = hoist.catenary_length_m;
  m.wheel_radius_m = hoist.wheel_radius_m;
  m.limit_pct = hoist.imbalance_limit_pct;
  return m.check();
}

std::optional<HoistFacts> stored_hoist_facts(Store& store) {
  HoistFacts h;
  const auto density = store.setting_number(setting::kRopeDensity);
  const auto length = store.setting_number(setting::kCatenaryLength);
  const auto radius = store.setting_number(setting::kWheelRadius);
  if (!density || !length || !radius) return std::nullopt;
  h.rope_density_kg_per_m = *density;
  h.catenary_length_m = *length;
  h.wheel_radius_m = *radius;
  h.imbalance_limit_pct = store.setting_number(setting::kImbalanceLimit).value_or(h.imbalance_limit_pct);
  h.min_excitation_mm = store.setting_number(setting::kMinExcitation).value_or(h.min_excitation_mm);
  return h;
}

ForecastOptions stored_forecast_options(Store& store) {
  ForecastOptions o;
  if (auto w = store.setting_number(setting::kWindowTrips); w && *w >= 3 && *w <= 1e4) o.window_trips = static_cast<std::size_t>(*w);
  if (auto m = store.setting_number(setting::kMinTrips); m && *m >= 3 && *m <= static_cast<double>(o.window_trips))
    o.min_trips = static_cast<std::size_t>(*m);
  return o;
}

std::unique_ptr<History> History::open(const HistoryOptions& options, std::string* error) {
  if (std::string why = options.check(); !why.empty()) {
    if (error) *error = why;
    return nullptr;
  }
  std::unique_ptr<History> h(new History());
  h->options_ = options;
  h->store_ = Store::open(options.file, OpenMode::kReadWrite, error);
  if (!h->store_) return nullptr;
  Store& s = *h->store_;
  const bool ok = s.set_setting(setting::kRopeDensity, options.hoist.rope_density_kg_per_m) &&
                  s.set_setting(setting::kCatenaryLength, options.hoist.catenary_length_m) &&
                  s.set_setting(setting::kWheelRadius, options.hoist.wheel_radius_m) &&
                  s.set_setting(setting::kImbalanceLimit, options.hoist.imbalance_limit_pct) &&
                  s.set_setting(setting::kMinExcitation, options.hoist.min_excitation_mm) &&
                  s.set_setting(setting::kWarnTrips, options.forecast_warn_trips) &&
                  s.set_setting(setting::kWindowTrips, static_cast<double>(options.forecast.window_trips)) &&
                  s.set_setting(setting::kMinTrips, static_cast<double>(options.forecast.min_trips)) &&
                  s.set_setting(setting::kBaselineTrips, static_cast<double>(options.baseline_trips));
  if (!ok) {
    if (error) *error = s.error();
    return nullptr;
  }
  h->recorder_ = std::make_unique<TripRecorder>(options.recorder);
  return h;
}

std::vector<wire::OutMessage> History::on_output(const wire::OutMessage& message) {
  std::vector<wire::OutMessage> out;
  auto trip = recorder_->on_message(message);
  if (!trip) return out;
  const auto id = store_->add_trip(*trip);
  if (!id) {
    ++counters_.write_failures;
    last_error_ = store_->error();
    return out;
  }
  ++counters_.trips_written;
  after_trip(*id, trip->trip.end_t_s, out);
  return out;
}

void History::after_trip(std::int64_t id, double end_t_s, std::vector<wire::OutMessage>& out) {
  Store& s = *store_;
  // Commissioning: the first K trips, until the baseline was set once (by them or a command).
  if (options_.baseline_trips > 0 && !s.setting_number(setting::kCommissioningDone)) {
    s.add_baseline(id, "commissioning", "commissioning", end_t_s);
    if (static_cast<int>(s.baseline().size()) >= options_.baseline_trips) s.set_setting(setting::kCommissioningDone, 1.0);
  }
  if (options_.retention.max_age_days || options_.retention.max_size_mib) {
    if (auto r = s.apply_retention(options_.retention, end_t_s)) counters_.trips_dropped += r->trips_dropped;
    else last_error_ = s.error();
  }
  const ForecastInputs in = forecast_inputs(s.recent_trips(options_.forecast.window_trips), options_.hoist);
  forecast_ = history::forecast(in.ropes, in.model, options_.forecast);
  out.push_back({wire::Kind::kEstimate, "estimate/forecast", forecast_payload(*forecast_, id), std::nullopt});
  // The History view's document, for readers without access to this file (docs/history.md).
  out.push_back({wire::Kind::kHistory, std::string(wire::kHistoryTripsPath), trips_document(s).dump(), std::nullopt});
}

wire::OutMessage History::baseline_command(std::string_view payload, double now_s) {
  const std::string reply = history::baseline_command(*store_, payload, now_s);
  if (reply.find("\"ok\":true") != std::string::npos) store_->set_setting(setting::kCommissioningDone, 1.0);
  return {wire::Kind::kReply, "event/command", reply, std::nullopt};
}

}  // namespace catenary::history
