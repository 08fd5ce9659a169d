#include "catenary/config/daemon_config.h"

#include <algorithm>
#include <filesystem>

#include "catenary/json/reader.h"

namespace catenary::config {

namespace {

using alarm::AlarmId;
using alarm::AlarmRule;
using alarm::OperatingState;
using json::ObjectReader;
using json::Range;

std::string resolve(const std::filesystem::path& base, const std::string& path) {
  if (path.empty()) return path;
  const std::filesystem::path p(path);
  return p.is_absolute() ? p.string() : (base / p).lexically_normal().string();
}

// Defaults of one alarm type; the thresholds' unit is the type's (docs/configuration.md).
struct TypeDefaults {
  const char* unit = "";
  alarm::LimitDirection direction = alarm::LimitDirection::kHigh;
  std::optional<double> warning = std::nullopt, alarm = std::nullopt, critical = std::nullopt;
  double deadband = 0, on_delay_s = 0, off_delay_s = 0;
  alarm::OperatingStateSet meaningful_in = alarm::OperatingStateSet::all();
  bool boolean = false;  // a yes/no condition (1 present, 0 absent)
};

constexpr alarm::OperatingStateSet kTurning{OperatingState::kAccelerating, OperatingState::kSteady,
                                            OperatingState::kDecelerating};

// The alarm defaults, by type. Collision: the predicted amplitudes of two adjacent catenaries
// as a share (%) of their clear spacing; amplitude: mm (50 mm is a published safety
// threshold); resonance: the smallest margin (%) of a natural frequency to a present
// harmonic, meaningful only at steady speed; deflection: mm, at the hoist file's groove limit
// and twice it, meaningful only while the wheels turn; imbalance: |b_k - 1| in % (10 % is a
// regulatory limit); equalizer, sensor, model: conditions (1 present, 0 clear).
TypeDefaults collision_defaults() {
  return {.unit = "%", .warning = 60, .alarm = 80, .critical = 100, .deadband = 5, .off_delay_s = 60};
}
TypeDefaults amplitude_defaults() {
  return {.unit = "mm", .warning = 40, .alarm = 50, .critical = 100, .deadband = 2, .off_delay_s = 60};
}
TypeDefaults resonance_defaults() {
  return {.unit = "%", .direction = alarm::LimitDirection::kLow, .warning = 5, .alarm = 3, .critical = 1,
          .deadband = 0.5, .on_delay_s = 10, .off_delay_s = 30, .meaningful_in = {OperatingState::kSteady}};
}
TypeDefaults deflection_defaults(double limit_mm) {
  return {.unit = "mm", .alarm = limit_mm, .critical = 2 * limit_mm, .deadband = 0.1, .on_delay_s = 10,
          .off_delay_s = 30, .meaningful_in = kTurning};
}
TypeDefaults imbalance_defaults() {
  return {.unit = "%", .warning = 7.5, .alarm = 10, .critical = 20, .deadband = 1, .on_delay_s = 10,
          .off_delay_s = 60};
}
TypeDefaults equalizer_defaults() { return {.alarm = 1, .on_delay_s = 30, .off_delay_s = 60, .boolean = true}; }
TypeDefaults sensor_defaults() { return {.warning = 1, .off_delay_s = 10, .boolean = true}; }
TypeDefaults model_defaults() { return {.warning = 1, .boolean = true}; }
// daemon: a condition of the service itself (a command subscription the broker refused).
TypeDefaults daemon_defaults() { return {.alarm = 1, .boolean = true}; }

// Reads one alarm type's section over its defaults into a rule template.
AlarmRule read_type(ObjectReader& alarms, const std::string& type, TypeDefaults d) {
  ObjectReader r = alarms.object(type, false);
  AlarmRule rule;
  rule.unit = d.unit;
  rule.direction = d.direction;
  auto threshold = [&](const char* key, std::optional<double> fallback) -> std::optional<double> {
    if (const nlohmann::json* v = r.value(key); v && v->is_null()) return std::nullopt;  // switched off
    if (!r.has(key)) return fallback;
    return r.number(key, Range::non_negative());
  };
  rule.warning = threshold("warning", d.warning);
  rule.alarm = threshold("alarm", d.alarm);
  rule.critical = threshold("critical", d.critical);
  rule.deadband = r.number_or("deadband", d.deadband, Range::non_negative());
  rule.on_delay_s = r.number_or("on_delay_s", d.on_delay_s, Range::between(0, 3600));
  rule.off_delay_s = r.number_or("off_delay_s", d.off_delay_s, Range::between(0, 3600));
  rule.max_shelve_s = r.number_or("max_shelve_s", 8 * 3600.0, Range::between(0, 7 * 86400.0));
  rule.meaningful_in = d.meaningful_in;
  rule.boolean = d.boolean;
  if (const nlohmann::json* states = r.array("meaningful_in", false)) {
    alarm::OperatingStateSet set;
    for (size_t i = 0; i < states->size(); ++i) {
      const auto& s = (*states)[i];
      const auto parsed = s.is_string() ? alarm::parse_operating_state(s.get<std::string>()) : std::nullopt;
      if (parsed) {
        set.insert(*parsed);
      } else {
        r.problems().add(r.key_path("meaningful_in") + "/" + std::to_string(i),
                         "expected one of \"stopped\", \"accelerating\", \"steady\", \"decelerating\", "
                         "\"unknown\", found " + json::describe_found(s));
      }
    }
    rule.meaningful_in = set;
  }
  r.finish();
  return rule;
}


std::vector<ingest::ChannelId> all_channels(int ropes) {
  using ingest::ChannelKind;
  std::vector<ingest::ChannelId> out;
  for (int k = 1; k <= ropes; ++k) {
    out.push_back({ChannelKind::kSheaveDeflection, k});
    out.push_back({ChannelKind::kEqualizerPressure, k});
    out.push_back({ChannelKind::kCatenaryTransverse, k});
  }
  for (ChannelKind kind : {ChannelKind::kDrumDeflection, ChannelKind::kWinderSpeed,
                           ChannelKind::kWinderPosition, ChannelKind::kWinderPayload})
    out.push_back({kind, 0});
  return out;
}

// The TLS section's rules (a CA to verify the broker; a certificate with its key) and the
// files' readability are the MQTT adapter's (mqtt::Options::validate), checked when the
// daemon turns this section into the client's options: they are not written twice.
void read_broker(ObjectReader& top, const std::filesystem::path& base, const HoistDescription& hoist,
                 BrokerConfig& o) {
  ObjectReader b = top.object("broker");
  o.host = b.string("host").value_or("");
  o.port = b.integer("port", 1, 65535, false).value_or(o.port);
  o.client_id = b.string("client_id", false).value_or("catenaryd-" + hoist.site + "-" + hoist.hoist);
  o.keepalive_s = b.integer("keepalive_s", 5, 65535, false).value_or(o.keepalive_s);
  o.read_interval_ms = b.integer("read_interval_ms", 0, 1000, false).value_or(o.read_interval_ms);
  o.username = b.string("username", false).value_or("");
  o.password_file = resolve(base, b.string("password_file", false).value_or(""));
  // A week at most: the broker keeps what is queued for the daemon that long.
  o.session_expiry_s = static_cast<std::uint32_t>(
      b.integer("session_expiry_s", 0, 7 * 86400, false).value_or(static_cast<int>(o.session_expiry_s)));
  o.reconnect_min_s = b.number_or("reconnect_min_s", o.reconnect_min_s, Range::positive());
  o.reconnect_max_s = b.number_or("reconnect_max_s", o.reconnect_max_s, Range::positive());
  // 1 KiB .. 16 MiB: the largest legitimate sensor block is about 10 KB.
  o.max_payload_bytes = static_cast<size_t>(
      b.integer("max_payload_bytes", 1024, 16 << 20, false).value_or(static_cast<int>(o.max_payload_bytes)));
  if (b.has("tls")) {
    ObjectReader t = b.object("tls");
    o.tls.enabled = true;
    o.tls.ca_file = resolve(base, t.string("ca_file", false).value_or(""));
    o.tls.ca_dir = resolve(base, t.string("ca_dir", false).value_or(""));
    o.tls.cert_file = resolve(base, t.string("cert_file", false).value_or(""));
    o.tls.key_file = resolve(base, t.string("key_file", false).value_or(""));
    o.tls.insecure_skip_verify = t.boolean("insecure_skip_verify", false).value_or(false);
    t.finish();
  }
  if (!o.password_file.empty() && o.username.empty())
    b.problems().add(b.key_path("password_file"), "a password needs \"username\"");
  b.finish();
}

// Channels whose entry names a Sparkplug metric ("sparkplug": {...}) are returned in
// `sparkplug_sources`, with where each was read in `sparkplug_paths`.
void read_channels(ObjectReader& top, MonitorConfig& c, std::vector<sparkplug::ChannelSource>& sparkplug_sources,
                   std::vector<std::string>& sparkplug_paths) {
  c.topics.prefix = c.topic_prefix;
  c.topics.rope_count = c.hoist.rope_count();
  ObjectReader inputs = top.object("inputs", false);
  c.topics.winder_position = inputs.boolean("winder_position", false).value_or(true);
  c.topics.winder_payload = inputs.boolean("winder_payload", false).value_or(true);
  c.topics.catenary_transverse = inputs.boolean("catenary_transverse", false).value_or(true);
  inputs.finish();
  const nlohmann::json* list = top.array("channels", false);
  if (!list) return;
  const auto known = all_channels(c.hoist.rope_count());
  for (size_t i = 0; i < list->size(); ++i) {
    ObjectReader ch((*list)[i], "/channels/" + std::to_string(i), top.problems());
    const auto name = ch.string("channel");
    wire::ChannelOverride o;
    bool found = false;
    if (name) {
      for (const auto& id : known) {
        if (ingest::channel_name(id) == *name) {
          o.channel = id;
          found = true;
        }
      }
      if (!found)
        top.problems().add(ch.key_path("channel"), "no such channel on this hoist: \"" + *name +
                                                       "\" (e.g. \"sheave-1-deflection\", \"cylinder-2-pressure\", \"winder-speed\")");
    }
    o.topic = ch.string("topic", false).value_or("");
    o.topic_absolute = ch.boolean("absolute", false).value_or(false);
    o.scale = ch.number_or("scale", 1.0, Range::any());
    o.offset = ch.number_or("offset", 0.0, Range::any());
    if (const nlohmann::json* spb = ch.value("sparkplug"); spb && found) {
      if (auto source = sparkplug::read_channel_source(*spb, ch.key_path("sparkplug"), o.channel, o.scale, o.offset,
                                                       top.problems())) {
        sparkplug_sources.push_back(*source);
        sparkplug_paths.push_back(ch.key_path("sparkplug"));
      }
    }
    ch.finish();
    if (found) c.topics.overrides.push_back(o);
  }
}

void read_cylinders(ObjectReader& top, MonitorConfig& c) {
  ObjectReader cyl = top.object("cylinders");
  estimate::CylinderConfig common;
  common.effective_area_m2 = cyl.number("effective_area_m2", Range::any()).value_or(0.0201);
  common.offset_n = cyl.number_or("offset_n", 0.0, Range::any());
  auto& cylinders = c.estimation.tension.cylinders;
  cylinders.assign(static_cast<size_t>(c.hoist.rope_count()), common);
  // Which key each cylinder's fields were read from, for the problems of TensionOptions.
  std::vector<std::pair<std::string, std::string>> keys;
  for (size_t i = 0; i < cylinders.size(); ++i) {
    keys.push_back({"cylinders/" + std::to_string(i) + "/effective_area_m2", "effective_area_m2"});
    keys.push_back({"cylinders/" + std::to_string(i) + "/offset_n", "offset_n"});
  }
  if (const nlohmann::json* per = cyl.array("per_cylinder", false)) {
    if (per->size() != cylinders.size()) {
      cyl.problems().add(cyl.key_path("per_cylinder"),
                         "expected one entry per rope (" + std::to_string(c.hoist.rope_count()) +
                             "), found " + std::to_string(per->size()));
    } else {
      for (size_t i = 0; i < per->size(); ++i) {
        ObjectReader one((*per)[i], cyl.key_path("per_cylinder") + "/" + std::to_string(i), cyl.problems());
        if (one.has("effective_area_m2"))
          keys[2 * i].second = "per_cylinder/" + std::to_string(i) + "/effective_area_m2";
        if (one.has("offset_n")) keys[2 * i + 1].second = "per_cylinder/" + std::to_string(i) + "/offset_n";
        cylinders[i].effective_area_m2 = one.number_or("effective_area_m2", common.effective_area_m2, Range::any());
        cylinders[i].offset_n = one.number_or("offset_n", common.offset_n, Range::any());
        one.finish();
      }
    }
  }
  OptionProblems found;
  for (const OptionProblem& p : c.estimation.tension.problems())
    if (p.field.rfind("cylinders/", 0) == 0) found.push_back(p);
  // Report each cylinder's problem once, at the key it came from (a shared value once).
  std::vector<std::string> seen;
  for (const OptionProblem& p : found) {
    std::string key = p.field;
    for (const auto& [field, k] : keys)
      if (field == p.field) key = k;
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    cyl.problems().add(cyl.key_path(key), p.what);
  }
  cyl.finish();
}

void read_estimation(ObjectReader& top, MonitorConfig& c) {
  ObjectReader e = top.object("estimation", false);
  EstimationConfig& est = c.estimation;
  est.publish_interval_s = e.number_or("publish_interval_s", est.publish_interval_s, Range::any());
  est.startup_grace_s = e.number_or("startup_grace_s", est.startup_grace_s, Range::any());
  est.resonance_min_excitation_mm =
      e.number_or("resonance_min_excitation_mm", est.resonance_min_excitation_mm, Range::any());
  est.harmonics.window_s = e.number_or("harmonic_window_s", est.harmonics.window_s, Range::any());
  est.tension.smoothing_time_constant_s =
      e.number_or("tension_smoothing_s", est.tension.smoothing_time_constant_s, Range::any());
  est.tension.band_window_s = e.number_or("imbalance_window_s", est.tension.band_window_s, Range::any());
  est.end_stop.window_s = e.number_or("end_stop_window_s", est.end_stop.window_s, Range::any());
  est.rotation.wheel_radius_m = c.hoist.parameters.wheel_radius_m;
  e.finish();
  OptionProblems found;
  for (const OptionProblem& p : est.problems())
    if (p.field.find("cylinders/") == std::string::npos) found.push_back(p);  // read_cylinders'
  add_option_problems(found, e.path(),
                      {{"harmonics/window_s", "harmonic_window_s"},
                       {"tension/smoothing_time_constant_s", "tension_smoothing_s"},
                       {"tension/band_window_s", "imbalance_window_s"},
                       {"end_stop/window_s", "end_stop_window_s"}},
                      top.problems());
}

void read_prediction(ObjectReader& top, MonitorConfig& c) {
  ObjectReader p = top.object("prediction", false);
  PredictionConfig& pc = c.prediction;
  pc.interval_s = p.number_or("interval_s", pc.interval_s, Range::any());
  pc.min_interval_s = p.number_or("min_interval_s", pc.min_interval_s, Range::any());
  pc.imbalance_change = p.number_or("imbalance_change", pc.imbalance_change, Range::any());
  pc.amplitude_change_mm = p.number_or("amplitude_change_mm", pc.amplitude_change_mm, Range::any());
  // Integers are bounded here (the reader says "expected an integer in [1, 41]"); the
  // other numbers by PredictionConfig::problems().
  pc.band_points = p.integer("band_points", 1, 41, false).value_or(pc.band_points);
  pc.mode_count = p.integer("modes", 1, 64, false).value_or(pc.mode_count);
  pc.time_step_s = p.number_or("time_step_s", pc.time_step_s, Range::any());
  pc.damping_ratio = p.number_or("damping_ratio", pc.damping_ratio, Range::any());
  pc.stale_after_s = p.number_or("stale_after_s", pc.stale_after_s, Range::any());
  pc.min_harmonic_mm = p.number_or("min_harmonic_mm", pc.min_harmonic_mm, Range::any());
  pc.trip_profiles = p.integer("trip_profiles", 1, 16, false).value_or(pc.trip_profiles);
  pc.advisory_interval_s = p.number_or("advisory_interval_s", pc.advisory_interval_s, Range::any());
  pc.advisory_creep_speed_m_per_s = p.number_or("advisory_creep_speed_m_per_s", pc.advisory_creep_speed_m_per_s, Range::any());
  pc.advisory_max_speed_m_per_s = p.number_or("advisory_max_speed_m_per_s", pc.advisory_max_speed_m_per_s, Range::any());
  p.finish();
  add_option_problems(pc.problems(), p.path(), {{"mode_count", "modes"}}, top.problems());
}

void read_commands(ObjectReader& top, MonitorConfig& c) {
  ObjectReader r = top.object("commands", false);
  CommandConfig& cc = c.commands;
  cc.max_age_s = r.number_or("max_age_s", cc.max_age_s, Range::any());
  cc.strict = r.boolean("strict", false).value_or(cc.strict);
  r.finish();
  add_option_problems(cc.problems(), r.path(), {}, top.problems());
}

void read_alarms(ObjectReader& top, MonitorConfig& c) {
  ObjectReader a = top.object("alarms", false);
  const double limit_mm = c.hoist.groove_deflection_limit_m * 1e3;
  const AlarmRule collision = read_type(a, "collision", collision_defaults());
  const AlarmRule amplitude = read_type(a, "amplitude", amplitude_defaults());
  const AlarmRule resonance = read_type(a, "resonance", resonance_defaults());
  const AlarmRule deflection = read_type(a, "deflection", deflection_defaults(limit_mm));
  const AlarmRule imbalance = read_type(a, "imbalance", imbalance_defaults());
  const AlarmRule equalizer = read_type(a, "equalizer", equalizer_defaults());
  const AlarmRule sensor = read_type(a, "sensor", sensor_defaults());
  const AlarmRule model = read_type(a, "model", model_defaults());
  const AlarmRule daemon = read_type(a, "daemon", daemon_defaults());
  a.finish();

  auto add = [&](const AlarmRule& tmpl, AlarmId id, std::string description) {
    AlarmRule r = tmpl;
    r.id = std::move(id);
    r.description = std::move(description);
    c.rules.push_back(r);
  };
  const int n = c.hoist.rope_count();
  for (int k = 1; k <= n; ++k) {
    const std::string ks = std::to_string(k);
    if (k < n) add(collision, alarm::collision_id(k), "catenaries " + ks + "# and " + std::to_string(k + 1) + "# collision risk");
    add(amplitude, alarm::amplitude_id(k), "catenary " + ks + "# vibration amplitude");
    add(resonance, alarm::resonance_id(k), "catenary " + ks + "# resonance margin");
    add(deflection, alarm::sheave_deflection_id(k), "head sheave " + ks + "# groove deflection");
    add(imbalance, alarm::imbalance_id(k), "rope " + ks + "# tension imbalance");
    add(equalizer, alarm::equalizer_id(k), "equilibrator cylinder " + ks + "# not equalising");
  }
  add(deflection, alarm::drum_deflection_id(), "drum groove deflection");
  add(model, alarm::model_id(), "catenary model predictions");
  add(daemon, alarm::daemon_id("commands"), "operator commands (cmd/...) reach the service");
  add(daemon, alarm::daemon_id("storage"), "the state directory holds the alarm states and the outbox");
  add(daemon, alarm::daemon_id("predictor"), "model runs complete (the prediction worker is not hung)");
  for (const auto& id : all_channels(n)) {
    const std::string name = ingest::channel_name(id);
    add(sensor, alarm::sensor_id(name), "sensor " + name);
  }
  for (const AlarmRule& r : c.rules) {
    if (std::string why = r.check(); !why.empty()) {
      top.problems().add("/alarms/" + std::string(alarm::type_name(r.id.type)), why);
      break;
    }
  }
}

// The history section; its forecast warnings join the alarm rules (one per rope).
void read_history(ObjectReader& top, const std::filesystem::path& base, const std::string& state_dir,
                  DaemonConfig& c) {
  ObjectReader h = top.object("history", false);
  HistoryConfig& hc = c.history;
  hc.enabled = h.boolean("enabled", false).value_or(false);
  hc.path = resolve(base, h.string("path", false).value_or(""));
  if (hc.path.empty()) hc.path = (std::filesystem::path(state_dir) / "history.sqlite").string();
  if (h.has("retention_days")) hc.retention_days = h.number("retention_days", Range::any());
  if (h.has("retention_mib")) hc.retention_mib = h.number("retention_mib", Range::any());
  hc.baseline_trips = h.integer("baseline_trips", 0, 1000, false).value_or(hc.baseline_trips);
  hc.forecast_warn_trips = h.number_or("forecast_warn_trips", hc.forecast_warn_trips, Range::any());
  hc.forecast_window_trips = h.integer("forecast_window_trips", 3, 10000, false).value_or(hc.forecast_window_trips);
  hc.forecast_min_trips = h.integer("forecast_min_trips", 3, 10000, false).value_or(hc.forecast_min_trips);
  h.finish();
  add_option_problems(hc.problems(), "/history", {}, top.problems());
  if (hc.enabled) add_forecast_rules(c);
}

}  // namespace

void add_forecast_rules(DaemonConfig& c) {
  c.history.enabled = true;
  for (const AlarmRule& r : c.monitor.rules)
    if (r.id.type == alarm::AlarmType::kForecast) return;  // once
  // A low alarm on the trips to resonance, evaluated once per trip (when estimate/forecast
  // comes): meaningful in every operating state; half a trip of deadband.
  for (int k = 1; k <= c.monitor.hoist.rope_count(); ++k) {
    AlarmRule r;
    r.id = alarm::forecast_id(k);
    r.description = "rope " + std::to_string(k) + "# forecast to reach resonance";
    r.unit = "trips";
    r.direction = alarm::LimitDirection::kLow;
    r.warning = c.history.forecast_warn_trips;
    r.deadband = 0.5;
    c.monitor.rules.push_back(r);
  }
}

OptionProblems HistoryConfig::problems() const {
  OptionProblems out;
  if (retention_days) check_range(out, "retention_days", *retention_days, 0, 1e6, true);
  if (retention_mib) check_range(out, "retention_mib", *retention_mib, 0, 1e6, true);
  if (baseline_trips < 0 || baseline_trips > 1000) out.push_back({"baseline_trips", "expected an integer in [0, 1000]"});
  check_range(out, "forecast_warn_trips", forecast_warn_trips, 0, 1e5, true);
  if (forecast_window_trips < 3) out.push_back({"forecast_window_trips", "expected an integer >= 3"});
  if (forecast_min_trips < 3 || forecast_min_trips > forecast_window_trips)
    out.push_back({"forecast_min_trips", "expected an integer in [3, forecast_window_trips]"});
  return out;
}

void add_option_problems(const OptionProblems& found, const std::string& base_path,
                         const std::vector<std::pair<std::string, std::string>>& keys,
                         json::Problems& problems) {
  for (const OptionProblem& p : found) {
    std::string key = p.field;
    for (const auto& [field, k] : keys)
      if (field == p.field) key = k;
    problems.add(base_path + "/" + key, p.what);
  }
}

std::optional<DaemonConfig> read_daemon_config(const nlohmann::json& doc, const std::string& base_dir,
                                              json::Problems& problems) {
  const size_t before = problems.list().size();
  auto failed = [&] { return problems.list().size() != before; };
  const std::filesystem::path base(base_dir);
  DaemonConfig c;
  MonitorConfig& m = c.monitor;
  ObjectReader top(doc, "", problems);
  const auto hoist_file = top.string("hoist_file");
  if (hoist_file) {
    c.hoist_file = resolve(base, *hoist_file);
    std::string hoist_error;
    std::error_code ec;
    if (!std::filesystem::exists(c.hoist_file, ec)) {
      // Say where it was looked for: a relative path is taken from this file's directory.
      const std::filesystem::path looked = std::filesystem::absolute(c.hoist_file, ec).lexically_normal();
      problems.add("/hoist_file", "no hoist file \"" + *hoist_file + "\": looked for " + looked.string() +
                                      (std::filesystem::path(*hoist_file).is_absolute()
                                           ? std::string()
                                           : " (a relative path is taken from the directory of the configuration "
                                             "file, " +
                                                 std::filesystem::absolute(base, ec).lexically_normal().string() + ")"));
    } else if (auto h = config::load_hoist_file(c.hoist_file, &hoist_error)) {
      m.hoist = *h;
    } else {
      problems.add("/hoist_file", "the hoist file is not valid:\n" + hoist_error);
    }
  }
  // The rest depends on the hoist: without one it is not read, and its keys are not called
  // unknown (finish() is not called).
  if (failed()) return std::nullopt;
  m.topic_prefix = top.string("topic_prefix", false).value_or("catenary/" + m.hoist.site + "/" + m.hoist.hoist);
  if (m.topic_prefix.empty() || m.topic_prefix.find_first_of("+#") != std::string::npos ||
      m.topic_prefix.back() == '/')
    problems.add("/topic_prefix", "expected a topic without wildcards or a trailing '/', found \"" + m.topic_prefix + "\"");
  read_broker(top, base, m.hoist, c.broker);
  std::vector<sparkplug::ChannelSource> sparkplug_sources;
  std::vector<std::string> sparkplug_paths;
  read_channels(top, m, sparkplug_sources, sparkplug_paths);
  read_cylinders(top, m);
  read_estimation(top, m);
  read_prediction(top, m);
  read_commands(top, m);
  read_alarms(top, m);
  c.state_dir = resolve(base, top.string("state_dir", false).value_or("/var/lib/catenaryd"));
  read_history(top, base, c.state_dir, c);
  c.log_level = top.choice("log_level", {"trace", "debug", "info", "warn", "error"}, false).value_or("info");
  m.event_clock = top.choice("clock", {"wall", "event"}, false).value_or("wall") == "event";
  c.sparkplug = sparkplug::read_options(top.value("sparkplug"), "/sparkplug", m.hoist.site, m.hoist.hoist,
                                        std::move(sparkplug_sources), sparkplug_paths, problems);
  top.value("web");  // catenary-web's section (docs/web.md): read by catenary-web, tolerated here
  top.finish();

  // Cross-checks that need the whole configuration.
  std::string why;
  if (!failed()) {
    auto topics = wire::TopicMap::build(m.topics, &why);
    if (!topics) problems.add("/channels", why);
  }
  if (!failed() && m.prediction.min_interval_s > m.prediction.interval_s)
    problems.add("/prediction/min_interval_s", "must not exceed /prediction/interval_s");
  if (failed()) return std::nullopt;
  return c;
}

std::optional<DaemonConfig> load_daemon_config(const std::string& file, std::string* error) {
  json::Problems problems;
  std::optional<DaemonConfig> c;
  if (const auto doc = json::parse_file(file, problems, 1 << 20))
    c = read_daemon_config(*doc, std::filesystem::path(file).parent_path().string(), problems);
  if (!c) {
    if (error) *error = problems.text(file);
    return std::nullopt;
  }
  c->file = file;
  return c;
}

OptionProblems CommandConfig::problems() const {
  OptionProblems out;
  check_range(out, "max_age_s", max_age_s, 0, 86400);
  return out;
}

OptionProblems PredictionConfig::problems() const {
  OptionProblems out;
  check_range(out, "interval_s", interval_s, 1, 86400);
  check_range(out, "min_interval_s", min_interval_s, 0, 86400);
  check_range(out, "imbalance_change", imbalance_change, 0, 1e308, true);
  check_range(out, "amplitude_change_mm", amplitude_change_mm, 0, 1e308, true);
  if (band_points < 1 || band_points > 41) out.push_back({"band_points", "expected an integer in [1, 41]"});
  if (mode_count < 1 || mode_count > 64) out.push_back({"mode_count", "expected an integer in [1, 64]"});
  check_range(out, "time_step_s", time_step_s, 1e-4, 0.01);
  // zeta in [0, 1): critically damped modes would not vibrate at all.
  if (!(damping_ratio >= 0 && damping_ratio < 1))
    out.push_back({"damping_ratio", "expected a number >= 0 and < 1, found " + std::to_string(damping_ratio)});
  check_range(out, "stale_after_s", stale_after_s, 0, 1e308, true);
  check_range(out, "min_harmonic_mm", min_harmonic_mm, 0, 1e308);
  if (trip_profiles < 1 || trip_profiles > 16) out.push_back({"trip_profiles", "expected an integer in [1, 16]"});
  // 0 turns the advisory off; otherwise no more often than the predictions can run.
  if (advisory_interval_s != 0) check_range(out, "advisory_interval_s", advisory_interval_s, 1, 86400 * 7);
  check_range(out, "advisory_creep_speed_m_per_s", advisory_creep_speed_m_per_s, 0, 30, true);
  check_range(out, "advisory_max_speed_m_per_s", advisory_max_speed_m_per_s, 0, 30);
  if (advisory_max_speed_m_per_s > 0 && advisory_max_speed_m_per_s < advisory_creep_speed_m_per_s)
    out.push_back({"advisory_max_speed_m_per_s", "must not be below advisory_creep_speed_m_per_s"});
  return out;
}

OptionProblems EstimationConfig::problems() const {
  OptionProblems out;
  check_range(out, "publish_interval_s", publish_interval_s, 0.1, 60);
  check_range(out, "startup_grace_s", startup_grace_s, 0, 3600);
  check_range(out, "resonance_min_excitation_mm", resonance_min_excitation_mm, 0, 1e308);
  auto nested = [&out](const char* prefix, const OptionProblems& found) {
    for (const OptionProblem& p : found) out.push_back({std::string(prefix) + "/" + p.field, p.what});
  };
  nested("rotation", rotation.problems());
  nested("harmonics", harmonics.problems());
  nested("tension", tension.problems());
  nested("end_stop", end_stop.problems());
  return out;
}

}  // namespace catenary::config
