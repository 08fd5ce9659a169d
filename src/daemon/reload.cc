// SIGHUP: the same file read again. A bad file changes nothing; a good one gets a new
// pipeline that carries the alarm states and event ids over (and the estimator windows when
// the hoist and the estimation inputs are unchanged), and a new client only when the
// connection's settings changed (docs/daemon.md "Signals").
#include <sstream>

#include <spdlog/spdlog.h>

#include "catenary/daemon/broker_options.h"
#include "catenary/daemon/daemon.h"

namespace catenary::daemon {

namespace {

// The settings whose change needs a new client (a new connection).
bool same_connection(const mqtt::Options& a, const mqtt::Options& b) {
  auto subs = [](const mqtt::Options& o) {
    std::vector<std::pair<std::string, int>> v;
    for (const auto& s : o.subscriptions) v.emplace_back(s.filter, s.qos);
    return v;
  };
  const auto will = [](const mqtt::Options& o) {
    return o.will ? o.will->topic + "\n" + o.will->payload : std::string();
  };
  return a.host == b.host && a.port == b.port && a.client_id == b.client_id &&
         a.keepalive_s == b.keepalive_s && a.connect_timeout_s == b.connect_timeout_s &&
         a.username == b.username && a.password == b.password && a.tls.enabled == b.tls.enabled &&
         a.tls.ca_file == b.tls.ca_file && a.tls.ca_dir == b.tls.ca_dir &&
         a.tls.cert_file == b.tls.cert_file && a.tls.key_file == b.tls.key_file &&
         a.tls.insecure_skip_verify == b.tls.insecure_skip_verify &&
         a.session_expiry_s == b.session_expiry_s && will(a) == will(b) &&
         a.backoff.min_s == b.backoff.min_s && a.backoff.max_s == b.backoff.max_s &&
         a.max_payload_bytes == b.max_payload_bytes && a.read_interval_ms == b.read_interval_ms &&
         subs(a) == subs(b);
}

}  // namespace

void Daemon::reload() {
  ++counters_.reloads;
  logger_->info("SIGHUP: reloading {}", config_->file);
  // The trip history is opened at start: its section (but the warning threshold) takes effect
  // at the next start, and the forecast rules follow the history that runs.
  auto keep_history_section = [this](config::DaemonConfig& next, const config::DaemonConfig& running) {
    const auto& a = next.history;
    const auto& b = running.history;
    if (a.enabled != b.enabled || a.path != b.path || a.retention_days != b.retention_days ||
        a.retention_mib != b.retention_mib || a.baseline_trips != b.baseline_trips ||
        a.forecast_window_trips != b.forecast_window_trips || a.forecast_min_trips != b.forecast_min_trips)
      logger_->warn("the history section changed: takes effect at the next start");
    const double warn_trips = next.history.forecast_warn_trips;
    next.history = running.history;
    next.history.forecast_warn_trips = warn_trips;
    std::erase_if(next.monitor.rules, [](const alarm::AlarmRule& r) { return r.id.type == alarm::AlarmType::kForecast; });
    if (next.history.enabled) config::add_forecast_rules(next);
  };
  std::string error;
  auto refuse = [&](const std::string& why) {
    ++counters_.reloads_refused;
    logger_->error("reload refused, the running configuration stays in use:");
    std::istringstream lines(why);
    for (std::string line; std::getline(lines, line);) logger_->error("  {}", line);
  };
  auto fresh = config::load_daemon_config(config_->file, &error);
  if (!fresh) return refuse(error);
  auto next = std::make_unique<config::DaemonConfig>(std::move(*fresh));
  keep_history_section(*next, *config_);
  auto monitor = std::make_unique<service::Monitor>(next->monitor, *predictor_);
  monitor->set_wall_offset_s(clock_->wall_offset_s());  // before it takes the shown states
  // A new gateway input (unborn: the gateways' next data asks them for a rebirth).
  auto gateway = make_gateway_input(*next);
  mqtt::Options options = client_options(next->broker);
  if (!complete_client_options(options, next->broker, monitor->topics().full(wire::kStatusPath),
                               input_subscriptions(*monitor, gateway.get()), 0, &error, monitor->topics().command_filter()))
    return refuse(error);
  if (json::Problems p; !check_client_options(options, p)) return refuse(p.text());
  if (next->state_dir != config_->state_dir)
    logger_->warn("state_dir changed to {}: takes effect at the next start (still {})", next->state_dir,
                  config_->state_dir);
  // Alarms the new configuration has not (another hoist file, fewer ropes): each ends with a
  // `removed` event, and its retained state leaves the broker, before the old monitor goes.
  if (const auto removed = monitor_->alarms_not_in(*monitor); !removed.empty()) {
    std::string names;
    for (const auto& id : removed) names += (names.empty() ? "" : ", ") + id.text();
    logger_->warn("the new configuration has no rule for {} alarm(s): removed ({})", removed.size(), names);
    std::vector<OutMessage> out;
    monitor_->remove_alarms(removed, service_now_s(), out);
    handle(out, service_now_s());
  }
  for (const auto& note : monitor->restore_alarms(monitor_->alarm_snapshot()))
    logger_->warn("alarm state: {}", note);
  monitor->reserve_event_ids_through(outbox_->max_id());
  // The same hoist and estimation inputs: the windows go on (alarms that need a full window
  // would otherwise be blind for its length after every reload).
  if (const std::string why = monitor->take_windows(*monitor_); why.empty())
    logger_->info("the hoist and the estimation inputs are unchanged: the estimator windows are kept");
  else
    logger_->warn("the estimator windows start empty: the new configuration changed {}", why);
  const bool reconnect = !same_connection(options, client_options_) ||
                         next->monitor.topic_prefix != config_->monitor.topic_prefix;
  next->state_dir = config_->state_dir;

  // The old monitor refers to the old configuration: drop it first.
  if (reconnect) {
    client_->stop();
    std::lock_guard lock(delivery_mutex_);
    in_flight_.clear();  // those events stay pending in the outbox: republished on connect
  }
  monitor_ = std::move(monitor);
  gateway_ = std::move(gateway);
  config_ = std::move(next);
  client_options_ = std::move(options);
  logger_->set_level(spdlog::level::from_str(config_->log_level));
  if (reconnect) {
    logger_->info("broker settings changed: reconnecting to {}:{}", client_options_.host, client_options_.port);
    client_.reset();
    std::string why;
    if (!make_client(&why)) logger_->error("the new MQTT client did not start: {}", why);
  } else {
    std::vector<wire::OutMessage> states = monitor_->alarm_states();
    for (auto& m : states) {
      wire::stamp_origin(m, origin_);
      publish_plain(m);
    }
  }
  save_state();
  logger_->info("configuration reloaded from {}", config_->file);
}

}  // namespace catenary::daemon
