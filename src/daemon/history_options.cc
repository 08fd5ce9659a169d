#include "catenary/daemon/history_options.h"

#include "catenary/alarm/alarm_id.h"

namespace catenary::daemon {

history::HistoryOptions history_options(const config::DaemonConfig& c, const std::string& file) {
  const config::HistoryConfig& h = c.history;
  const auto& hoist = c.monitor.hoist.parameters;
  history::HistoryOptions o;
  o.file = file.empty() ? h.path : file;
  o.retention.max_age_days = h.retention_days;
  o.retention.max_size_mib = h.retention_mib;
  o.recorder.min_excitation_mm = c.monitor.estimation.resonance_min_excitation_mm;
  o.forecast.window_trips = static_cast<std::size_t>(h.forecast_window_trips);
  o.forecast.min_trips = static_cast<std::size_t>(h.forecast_min_trips);
  o.hoist.rope_density_kg_per_m = hoist.main_rope_density_kg_per_m;
  o.hoist.catenary_length_m = hoist.catenary_length_m;
  o.hoist.wheel_radius_m = hoist.wheel_radius_m;
  o.hoist.min_excitation_mm = c.monitor.estimation.resonance_min_excitation_mm;
  // The regulation's limit on |b - 1| is the imbalance alarm's alarm level (%), 10 % unless
  // configured otherwise.
  for (const alarm::AlarmRule& r : c.monitor.rules)
    if (r.id == alarm::imbalance_id(1) && r.alarm) o.hoist.imbalance_limit_pct = *r.alarm;
  o.baseline_trips = h.baseline_trips;
  o.forecast_warn_trips = h.forecast_warn_trips;
  return o;
}

}  // namespace catenary::daemon
