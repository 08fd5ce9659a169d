#include "catenary/service/daemon_config.h"

#include <filesystem>

#include "catenary/json/reader.h"

namespace catenary::service {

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
  const char* unit;
  alarm::LimitDirection direction;
  std::optional<double> warning, alarm, critical;
  double deadband, on_delay_s, off_delay_s;
  alarm::OperatingStateSet meaningful_in;
};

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

void read_broker(ObjectReader& top, const std::filesystem::path& base, DaemonConfig& c) {
  ObjectReader b = top.object("broker");
  mqtt::Options& o = c.broker;
  o.host = b.string("host").value_or("");
  o.port = b.integer("port", 1, 65535, false).value_or(1883);
  o.client_id = b.string("client_id", false).value_or("catenaryd-" + c.hoist.site + "-" + c.hoist.hoist);
  o.keepalive_s = b.integer("keepalive_s", 5, 65535, false).value_or(30);
  o.username = b.string("username", false).value_or("");
  c.password_file = resolve(base, b.string("password_file", false).value_or(""));
  o.session_expiry_s = static_cast<std::uint32_t>(
      b.integer("session_expiry_s", 0, 7 * 86400, false).value_or(86400));
  o.backoff.min_s = b.number_or("reconnect_min_s", 0.5, Range::positive());
  o.backoff.max_s = b.number_or("reconnect_max_s", 30.0, Range::positive());
  o.max_payload_bytes = static_cast<size_t>(
      b.integer("max_payload_bytes", 1024, 16 << 20, false).value_or(256 * 1024));
  if (b.has("tls")) {
    ObjectReader t = b.object("tls");
    o.tls.enabled = true;
    o.tls.ca_file = resolve(base, t.string("ca_file", false).value_or(""));
    o.tls.ca_dir = resolve(base, t.string("ca_dir", false).value_or(""));
    o.tls.cert_file = resolve(base, t.string("cert_file", false).value_or(""));
    o.tls.key_file = resolve(base, t.string("key_file", false).value_or(""));
    o.tls.insecure_skip_verify = t.boolean("insecure_skip_verify", false).value_or(false);
    if (o.tls.ca_file.empty() && o.tls.ca_dir.empty())
      b.problems().add(t.path(), "needs \"ca_file\" or \"ca_dir\" to verify the broker");
    if (o.tls.cert_file.empty() != o.tls.key_file.empty())
      b.problems().add(t.path(), "\"cert_file\" and \"key_file\" go together");
    t.finish();
  }
  if (!c.password_file.empty() && o.username.empty())
    b.problems().add(b.key_path("password_file"), "a password needs \"username\"");
  b.finish();
}

void read_channels(ObjectReader& top, DaemonConfig& c) {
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
    ingest::ChannelOverride o;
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
    ch.finish();
    if (found) c.topics.overrides.push_back(o);
  }
}

void read_cylinders(ObjectReader& top, DaemonConfig& c) {
  ObjectReader cyl = top.object("cylinders");
  estimate::CylinderConfig common;
  common.effective_area_m2 = cyl.number("effective_area_m2", Range::positive()).value_or(0.0201);
  common.offset_n = cyl.number_or("offset_n", 0.0, Range::any());
  c.estimation.tension.cylinders.assign(static_cast<size_t>(c.hoist.rope_count()), common);
  if (const nlohmann::json* per = cyl.array("per_cylinder", false)) {
    if (per->size() != c.estimation.tension.cylinders.size()) {
      cyl.problems().add(cyl.key_path("per_cylinder"),
                         "expected one entry per rope (" + std::to_string(c.hoist.rope_count()) +
                             "), found " + std::to_string(per->size()));
    } else {
      for (size_t i = 0; i < per->size(); ++i) {
        ObjectReader one((*per)[i], cyl.key_path("per_cylinder") + "/" + std::to_string(i), cyl.problems());
        auto& target = c.estimation.tension.cylinders[i];
        target.effective_area_m2 = one.number_or("effective_area_m2", common.effective_area_m2, Range::positive());
        target.offset_n = one.number_or("offset_n", common.offset_n, Range::any());
        one.finish();
      }
    }
  }
  cyl.finish();
}

void read_estimation(ObjectReader& top, DaemonConfig& c) {
  ObjectReader e = top.object("estimation", false);
  EstimationConfig& est = c.estimation;
  est.publish_interval_s = e.number_or("publish_interval_s", 1.0, Range::between(0.1, 60));
  est.startup_grace_s = e.number_or("startup_grace_s", 30.0, Range::between(0, 3600));
  est.resonance_min_excitation_mm = e.number_or("resonance_min_excitation_mm", 0.1, Range::non_negative());
  est.harmonics.window_s = e.number_or("harmonic_window_s", 20.0, Range::between(2, 600));
  est.tension.smoothing_time_constant_s = e.number_or("tension_smoothing_s", 2.0, Range::between(0, 600));
  est.tension.band_window_s = e.number_or("imbalance_window_s", 90.0, Range::between(1, 3600));
  est.end_stop.window_s = e.number_or("end_stop_window_s", 60.0, Range::between(5, 3600));
  est.rotation.wheel_radius_m = c.hoist.parameters.wheel_radius_m;
  e.finish();
}

void read_prediction(ObjectReader& top, DaemonConfig& c) {
  ObjectReader p = top.object("prediction", false);
  PredictionConfig& pc = c.prediction;
  pc.interval_s = p.number_or("interval_s", pc.interval_s, Range::between(1, 86400));
  pc.min_interval_s = p.number_or("min_interval_s", pc.min_interval_s, Range::between(0, 86400));
  pc.imbalance_change = p.number_or("imbalance_change", pc.imbalance_change, Range::positive());
  pc.amplitude_change_mm = p.number_or("amplitude_change_mm", pc.amplitude_change_mm, Range::positive());
  pc.band_points = p.integer("band_points", 1, 41, false).value_or(pc.band_points);
  pc.mode_count = p.integer("modes", 1, 64, false).value_or(pc.mode_count);
  pc.time_step_s = p.number_or("time_step_s", pc.time_step_s, Range::between(1e-4, 0.01));
  pc.damping_ratio = p.number_or("damping_ratio", pc.damping_ratio, {0, 1, false, true});
  pc.stale_after_s = p.number_or("stale_after_s", pc.stale_after_s, Range::positive());
  pc.min_harmonic_mm = p.number_or("min_harmonic_mm", pc.min_harmonic_mm, Range::non_negative());
  p.finish();
}

void read_alarms(ObjectReader& top, DaemonConfig& c) {
  using alarm::LimitDirection;
  using alarm::Severity;
  ObjectReader a = top.object("alarms", false);
  const double limit_mm = c.hoist.groove_deflection_limit_m * 1e3;
  const alarm::OperatingStateSet all = alarm::OperatingStateSet::all();
  const alarm::OperatingStateSet turning{OperatingState::kAccelerating, OperatingState::kSteady,
                                         OperatingState::kDecelerating};
  const AlarmRule collision = read_type(a, "collision", {"%", LimitDirection::kHigh, 60, 80, 100, 5, 0, 60, all});
  const AlarmRule amplitude = read_type(a, "amplitude", {"mm", LimitDirection::kHigh, 40, 50, 100, 2, 0, 60, all});
  const AlarmRule resonance = read_type(a, "resonance", {"%", LimitDirection::kLow, 5, 3, 1, 0.5, 10, 30,
                                                         {OperatingState::kSteady}});
  const AlarmRule deflection = read_type(a, "deflection", {"mm", LimitDirection::kHigh, std::nullopt, limit_mm,
                                                           2 * limit_mm, 0.1, 10, 30, turning});
  const AlarmRule imbalance = read_type(a, "imbalance", {"%", LimitDirection::kHigh, 7.5, 10, 20, 1, 10, 60, all});
  const AlarmRule equalizer = read_type(a, "equalizer", {"", LimitDirection::kHigh, std::nullopt, 1, std::nullopt, 0, 30, 60, all});
  const AlarmRule sensor = read_type(a, "sensor", {"", LimitDirection::kHigh, 1, std::nullopt, std::nullopt, 0, 0, 10, all});
  const AlarmRule model = read_type(a, "model", {"", LimitDirection::kHigh, 1, std::nullopt, std::nullopt, 0, 0, 0, all});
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

}  // namespace

std::optional<DaemonConfig> read_daemon_config(const nlohmann::json& doc, const std::string& base_dir,
                                              json::Problems& problems) {
  const size_t before = problems.list().size();
  auto failed = [&] { return problems.list().size() != before; };
  const std::filesystem::path base(base_dir);
  DaemonConfig c;
  ObjectReader top(doc, "", problems);
  const auto hoist_file = top.string("hoist_file");
  if (hoist_file) {
    c.hoist_file = resolve(base, *hoist_file);
    std::string hoist_error;
    if (auto h = config::load_hoist_file(c.hoist_file, &hoist_error)) {
      c.hoist = *h;
    } else {
      problems.add("/hoist_file", "the hoist file is not valid:\n" + hoist_error);
    }
  }
  if (failed()) {
    top.finish();
    return std::nullopt;  // the rest depends on the hoist
  }
  c.topic_prefix = top.string("topic_prefix", false).value_or("catenary/" + c.hoist.site + "/" + c.hoist.hoist);
  if (c.topic_prefix.empty() || c.topic_prefix.find_first_of("+#") != std::string::npos ||
      c.topic_prefix.back() == '/')
    problems.add("/topic_prefix", "expected a topic without wildcards or a trailing '/', found \"" + c.topic_prefix + "\"");
  read_broker(top, base, c);
  read_channels(top, c);
  read_cylinders(top, c);
  read_estimation(top, c);
  read_prediction(top, c);
  read_alarms(top, c);
  c.state_dir = resolve(base, top.string("state_dir", false).value_or("/var/lib/catenaryd"));
  c.log_level = top.choice("log_level", {"trace", "debug", "info", "warn", "error"}, false).value_or("info");
  c.event_clock = top.choice("clock", {"wall", "event"}, false).value_or("wall") == "event";
  top.value("web");  // catenary-web's section (docs/web.md): read by catenary-web, tolerated here
  top.finish();

  // Cross-checks that need the whole configuration.
  std::string why;
  if (!failed()) {
    auto topics = ingest::TopicMap::build(c.topics, &why);
    if (!topics) problems.add("/channels", why);
  }
  if (!failed() && c.prediction.min_interval_s > c.prediction.interval_s)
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

}  // namespace catenary::service
