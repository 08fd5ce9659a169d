#include "catenary/synth/scenario_reader.h"

#include <cmath>
#include <filesystem>

namespace catenary::synth {

using json::ObjectReader;
using json::Range;

namespace {

std::vector<HarmonicSpec> read_harmonics(ObjectReader& wheel, json::Problems& problems) {
  std::vector<HarmonicSpec> out;
  const nlohmann::json* list = wheel.array("harmonics", false);
  if (!list) return out;
  for (size_t i = 0; i < list->size(); ++i) {
    ObjectReader h((*list)[i], wheel.key_path("harmonics") + "/" + std::to_string(i), problems);
    HarmonicSpec s;
    s.order = h.integer("order", 1, 20).value_or(1);
    s.amplitude_mm = h.number("amp_mm", Range::non_negative()).value_or(0);
    s.phase_deg = h.number_or("phase_deg", 0.0, Range::between(-360, 360));
    h.finish();
    out.push_back(s);
  }
  return out;
}

void read_stream(ObjectReader& r, StreamSpec& s, const std::string& rate_key,
                 const std::string& block_key, const std::string& enabled_key) {
  if (!enabled_key.empty()) s.enabled = r.boolean(enabled_key, false).value_or(s.enabled);
  s.rate_hz = r.number_or(rate_key, s.rate_hz, {0, 10000, true, false});
  s.block_s = r.number_or(block_key, s.block_s, {0, 10, true, false});
  const double n = s.rate_hz * s.block_s;
  if (std::abs(n - std::round(n)) > 1e-6 || std::round(n) < 1) {
    r.problems().add(r.key_path(block_key),
                     "rate x block must be a whole number of samples >= 1, found " +
                         std::to_string(n));
  }
}

std::optional<model::Load> read_load(ObjectReader& r) {
  auto v = r.choice("load", {"empty", "full"}, false);
  if (!v) return std::nullopt;
  return *v == "full" ? model::Load::kFull : model::Load::kEmpty;
}

// Every channel of a hoist of n ropes, for fault channel names.
std::vector<ingest::ChannelId> all_channels(int ropes) {
  using K = ingest::ChannelKind;
  std::vector<ingest::ChannelId> out;
  for (int k = 1; k <= ropes; ++k) out.push_back({K::kSheaveDeflection, k});
  out.push_back({K::kDrumDeflection, 0});
  for (int k = 1; k <= ropes; ++k) out.push_back({K::kEqualizerPressure, k});
  out.push_back({K::kWinderSpeed, 0});
  out.push_back({K::kWinderPosition, 0});
  out.push_back({K::kWinderPayload, 0});
  for (int k = 1; k <= ropes; ++k) out.push_back({K::kCatenaryTransverse, k});
  return out;
}

void read_expect(ObjectReader& top, Scenario& s, json::Problems& problems) {
  ObjectReader e = top.object("expect", false);
  if (!top.has("expect")) return;
  nlohmann::json copy = nlohmann::json::object();
  for (const char* key : {"raise", "may_raise", "not_raise", "not_raise_types"}) {
    const nlohmann::json* list = e.array(key, false);
    if (!list) continue;
    bool strings = true;
    for (size_t i = 0; i < list->size(); ++i) {
      if (!(*list)[i].is_string()) {
        problems.add(e.key_path(key) + "/" + std::to_string(i),
                     "expected a string, found " + json::describe_found((*list)[i]));
        strings = false;
      }
    }
    // Copied only when valid: copying (and dumping) a value recurses, and a deeply nested
    // array here would overflow the stack (found by tests/fuzz/fuzz_scenario_reader).
    if (strings) copy[key] = *list;
  }
  // The largest amplitude any prediction/catenary-<k> may state (mm): a check of the model
  // on the log, beside the alarms.
  if (auto mm = e.number("max_predicted_amplitude_mm", Range::positive(), false))
    copy["max_predicted_amplitude_mm"] = *mm;
  e.finish();
  s.expect_json = copy.dump();
}

}  // namespace

const char* fault_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::kStop: return "stop";
    case FaultKind::kStuck: return "stuck";
    case FaultKind::kEndStop: return "end_stop";
    case FaultKind::kMalformed: return "malformed";
    case FaultKind::kDuplicate: return "duplicate";
    case FaultKind::kGap: return "gap";
    case FaultKind::kOutOfRange: return "out_of_range";
  }
  return "?";
}

std::optional<Scenario> read_scenario(const nlohmann::json& doc, const std::string& base_dir,
                                      json::Problems& problems) {
  const size_t before = problems.list().size();
  Scenario s;
  ObjectReader top(doc, "", problems);
  s.name = top.string("name", false).value_or("");
  s.statement = top.string("statement", false).value_or("");
  read_expect(top, s, problems);

  bool hoist_ok = false;
  if (auto hoist_file = top.string("hoist_file")) {
    std::filesystem::path p(*hoist_file);
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    std::string error;
    if (auto h = config::load_hoist_file(p.string(), &error)) {
      s.hoist = *h;
      hoist_ok = true;
    } else {
      // One problem per line of the hoist file's report, under this key.
      size_t start = 0;
      while (start < error.size()) {
        size_t end = error.find('\n', start);
        if (end == std::string::npos) end = error.size();
        if (end > start) problems.add(top.key_path("hoist_file"), error.substr(start, end - start));
        start = end + 1;
      }
    }
  }
  const int ropes = hoist_ok ? s.hoist.rope_count() : 0;
  s.topic_prefix = top.string("topic_prefix", false)
                       .value_or(hoist_ok ? "catenary/" + s.hoist.site + "/" + s.hoist.hoist : "");
  if (top.has("topic_prefix") && (s.topic_prefix.empty() || s.topic_prefix.find_first_of("+#") != std::string::npos ||
                                  s.topic_prefix.back() == '/'))
    problems.add(top.key_path("topic_prefix"), "expected a topic without wildcards or trailing '/'");
  s.start_epoch_s = top.number_or("start_epoch_s", s.start_epoch_s, Range::between(946684800, 4000000000.0));
  s.seed = static_cast<std::uint64_t>(top.number_or("seed", 1, Range::between(0, 9007199254740991.0)));
  if (top.has("seed") && doc["seed"].is_number_float()) problems.add(top.key_path("seed"), "expected an integer");

  // Time line.
  ObjectReader timing = top.object("timing", false);
  s.rest_before_first_s = timing.number_or("rest_before_first_s", s.rest_before_first_s, Range::between(0, 3600));
  s.rest_between_s = timing.number_or("rest_between_s", s.rest_between_s, Range::between(0, 3600));
  s.rest_after_last_s = timing.number_or("rest_after_last_s", s.rest_after_last_s, Range::between(0, 3600));
  timing.finish();

  if (const nlohmann::json* trips = top.array("trips", false)) {
    if (trips->empty()) problems.add(top.key_path("trips"), "expected at least one trip");
    if (trips->size() > 100) problems.add(top.key_path("trips"), "at most 100 trips");
    for (size_t i = 0; i < trips->size() && i < 100; ++i) {
      ObjectReader t((*trips)[i], "/trips/" + std::to_string(i), problems);
      TripSpec spec;
      spec.load = read_load(t);
      if (auto d = t.choice("direction", {"descending", "ascending"}, false))
        spec.direction = *d == "ascending" ? model::TripDirection::kAscending : model::TripDirection::kDescending;
      if (t.has("cruise_speed_m_per_s")) spec.cruise_speed_m_per_s = t.number("cruise_speed_m_per_s", {0, 30, true, false});
      if (t.has("distance_m")) spec.distance_m = t.number("distance_m", Range::positive());
      t.finish();
      s.trips.push_back(spec);
    }
  } else {
    s.trips.assign(2, TripSpec{});
  }

  // Deflections.
  ObjectReader sheaves_r = top.object("deflection", false);
  read_stream(sheaves_r, s.deflection.stream, "rate_hz", "block_s", "");
  s.deflection.noise_mm = sheaves_r.number_or("noise_mm", s.deflection.noise_mm, Range::between(0, 100));
  s.deflection.spike_rate_per_min = sheaves_r.number_or("spike_rate_per_min", s.deflection.spike_rate_per_min, Range::between(0, 600));
  s.deflection.spike_mm = sheaves_r.number_or("spike_mm", s.deflection.spike_mm, Range::between(0, 1000));
  s.sheaves.assign(static_cast<size_t>(ropes), {});
  if (const nlohmann::json* list = sheaves_r.array("sheaves", false)) {
    if (hoist_ok && static_cast<int>(list->size()) != ropes)
      problems.add(sheaves_r.key_path("sheaves"), "expected one entry per rope (" + std::to_string(ropes) +
                                                      "), found " + std::to_string(list->size()));
    for (size_t i = 0; i < list->size(); ++i) {
      ObjectReader w((*list)[i], sheaves_r.key_path("sheaves") + "/" + std::to_string(i), problems);
      auto h = read_harmonics(w, problems);
      w.finish();
      if (i < s.sheaves.size()) s.sheaves[i] = h;
    }
  }
  {
    ObjectReader drum = sheaves_r.object("drum", false);
    s.drum = read_harmonics(drum, problems);
    drum.finish();
  }
  sheaves_r.finish();

  // Equalizer.
  ObjectReader eq = top.object("equalizer", false);
  read_stream(eq, s.equalizer.stream, "rate_hz", "block_s", "");
  s.equalizer.area_m2 = eq.number_or("area_m2", s.equalizer.area_m2, {0, 10, true, false});
  s.equalizer.offset_n = eq.number_or("offset_n", s.equalizer.offset_n, Range::between(-1e7, 1e7));
  s.equalizer.noise_mpa = eq.number_or("noise_mpa", s.equalizer.noise_mpa, Range::between(0, 10));
  s.equalizer.fluctuation = eq.number_or("fluctuation", s.equalizer.fluctuation, Range::between(0, 0.5));
  s.equalizer.fluctuation_components = eq.integer("fluctuation_components", 0, 10, false).value_or(s.equalizer.fluctuation_components);
  s.equalizer.fluctuation_min_period_s = eq.number_or("fluctuation_min_period_s", s.equalizer.fluctuation_min_period_s, {0, 1e5, true, false});
  s.equalizer.fluctuation_max_period_s = eq.number_or("fluctuation_max_period_s", s.equalizer.fluctuation_max_period_s, {0, 1e5, true, false});
  if (s.equalizer.fluctuation_max_period_s < s.equalizer.fluctuation_min_period_s)
    problems.add(eq.key_path("fluctuation_max_period_s"), "must be >= fluctuation_min_period_s");
  s.equalizer.imbalance.assign(static_cast<size_t>(ropes), 1.0);
  if (const nlohmann::json* b = eq.array("imbalance", false)) {
    if (hoist_ok && static_cast<int>(b->size()) != ropes)
      problems.add(eq.key_path("imbalance"), "expected one b_k per rope (" + std::to_string(ropes) +
                                                 "), found " + std::to_string(b->size()));
    for (size_t i = 0; i < b->size(); ++i) {
      const auto& v = (*b)[i];
      const std::string path = eq.key_path("imbalance") + "/" + std::to_string(i);
      if (!v.is_number() || !(v.get<double>() > 0.1 && v.get<double>() < 3))
        problems.add(path, "expected a number in (0.1, 3), found " + json::describe_found(v));
      else if (i < s.equalizer.imbalance.size()) s.equalizer.imbalance[i] = v.get<double>();
    }
  }
  if (const nlohmann::json* d = eq.array("drift_per_trip", false)) {
    if (hoist_ok && static_cast<int>(d->size()) != ropes)
      problems.add(eq.key_path("drift_per_trip"), "expected one d_k per rope (" + std::to_string(ropes) +
                                                      "), found " + std::to_string(d->size()));
    const size_t trips = s.trips.size();
    for (size_t i = 0; i < d->size(); ++i) {
      const auto& v = (*d)[i];
      const std::string path = eq.key_path("drift_per_trip") + "/" + std::to_string(i);
      if (!v.is_number() || !(v.get<double>() >= -0.2 && v.get<double>() <= 0.2)) {
        problems.add(path, "expected a number in [-0.2, 0.2], found " + json::describe_found(v));
        continue;
      }
      s.equalizer.drift_per_trip.push_back(v.get<double>());
      if (i >= s.equalizer.imbalance.size() || trips == 0) continue;
      // The last trip's share must stay where b_k0 may be.
      const double last = s.equalizer.imbalance[i] + static_cast<double>(trips - 1) * v.get<double>();
      if (!(last > 0.1 && last < 3))
        problems.add(path, "b_k0 + (trips - 1) x d_k = " + std::to_string(last) +
                               " at the last trip, outside (0.1, 3)");
    }
  }
  eq.finish();

  // Winder.
  ObjectReader winder = top.object("winder", false);
  read_stream(winder, s.speed, "speed_rate_hz", "speed_block_s", "");
  read_stream(winder, s.position, "position_rate_hz", "position_block_s", "position");
  s.payload = winder.boolean("payload", false).value_or(true);
  winder.finish();

  // Transverse.
  ObjectReader tr = top.object("transverse", false);
  read_stream(tr, s.transverse.stream, "rate_hz", "block_s", "enabled");
  s.transverse.mode_count = tr.integer("modes", 1, 64, false).value_or(s.transverse.mode_count);
  s.transverse.time_step_s = tr.number_or("time_step_s", s.transverse.time_step_s, {0, 0.1, true, false});
  s.transverse.damping_ratio = tr.number_or("damping_ratio", s.transverse.damping_ratio, Range::between(0, 1));
  s.transverse.noise_mm = tr.number_or("noise_mm", s.transverse.noise_mm, Range::between(0, 100));
  tr.finish();

  // Gateway.
  ObjectReader gw = top.object("gateway", false);
  s.latency_min_ms = gw.number_or("latency_min_ms", s.latency_min_ms, Range::between(0, 10000));
  s.latency_max_ms = gw.number_or("latency_max_ms", s.latency_max_ms, Range::between(0, 10000));
  if (s.latency_max_ms < s.latency_min_ms) problems.add(gw.key_path("latency_max_ms"), "must be >= latency_min_ms");
  gw.finish();

  // Faults.
  if (const nlohmann::json* faults = top.array("faults", false)) {
    const auto channels = all_channels(ropes);
    for (size_t i = 0; i < faults->size(); ++i) {
      ObjectReader f((*faults)[i], "/faults/" + std::to_string(i), problems);
      FaultSpec spec;
      auto type = f.choice("type", {"stop", "stuck", "end_stop", "malformed", "duplicate", "gap", "out_of_range"});
      if (type) {
        for (FaultKind k : {FaultKind::kStop, FaultKind::kStuck, FaultKind::kEndStop, FaultKind::kMalformed,
                            FaultKind::kDuplicate, FaultKind::kGap, FaultKind::kOutOfRange})
          if (*type == fault_name(k)) spec.kind = k;
      }
      if (auto ch = f.string("channel")) {
        bool found = false;
        std::string names;
        for (const auto& c : channels) {
          names += (names.empty() ? "" : ", ") + ingest::channel_name(c);
          if (ingest::channel_name(c) == *ch) {
            spec.channel = c;
            found = true;
          }
        }
        if (!found && hoist_ok) problems.add(f.key_path("channel"), "expected a channel of this hoist (" + names + "), found \"" + *ch + "\"");
        if (found && type && spec.kind == FaultKind::kEndStop && spec.channel.kind != ingest::ChannelKind::kEqualizerPressure)
          problems.add(f.key_path("channel"), "end_stop applies to a cylinder's pressure (cylinder-<k>-pressure)");
      }
      spec.start_s = f.number_or("start_s", 0, Range::non_negative());
      spec.end_s = f.number_or("end_s", 1e9, Range::non_negative());
      if (spec.end_s <= spec.start_s) problems.add(f.key_path("end_s"), "must be > start_s");
      spec.fraction = f.number_or("fraction", spec.fraction, {0, 1, true, false});
      spec.value = f.number_or("value", spec.value, Range::any());
      spec.drift_per_s = f.number_or("drift_per_s", spec.drift_per_s, Range::between(-1, 1));
      f.finish();
      s.faults.push_back(spec);
    }
  }
  top.finish();
  if (problems.list().size() != before) return std::nullopt;
  return s;
}

std::optional<Scenario> load_scenario_file(const std::string& file, std::string* error) {
  json::Problems problems;
  auto doc = json::parse_file(file, problems);
  std::optional<Scenario> s;
  if (doc) s = read_scenario(*doc, std::filesystem::path(file).parent_path().string(), problems);
  if (!s && error) *error = problems.text(file);
  return s;
}

}  // namespace catenary::synth
