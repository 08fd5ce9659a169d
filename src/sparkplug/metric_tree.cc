#include "catenary/sparkplug/metric_tree.h"

#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

namespace catenary::sparkplug {

namespace {

using nlohmann::json;

std::string alarm_prefix(const alarm::AlarmId& id) { return "alarm/" + id.text() + "/"; }

// "sheave-3" -> 3, "catenary-12" -> 12, for the given stem; nullopt otherwise.
std::optional<int> numbered(std::string_view text, std::string_view stem) {
  if (text.substr(0, stem.size()) != stem) return std::nullopt;
  const std::string_view digits = text.substr(stem.size());
  if (digits.empty() || digits.size() > 6) return std::nullopt;
  int k = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    k = k * 10 + (c - '0');
  }
  return k;
}

// Collects the updates of one message.
class Updates {
 public:
  Updates(const Catalogue& catalogue, std::uint64_t t_ms, MapResult& out)
      : catalogue_(catalogue), t_ms_(t_ms), out_(out) {}

  void set(const std::string& name, Value v) {
    const auto i = catalogue_.index(name);
    if (!i) return;  // not in this hoist's catalogue (another rope count, order)
    out_.updates.push_back({*i, std::move(v), t_ms_});
  }
  // A JSON number as a Double; null (or NaN written as null) as null; absent: nothing.
  void number(const std::string& name, const json& object, const char* key, bool valid = true) {
    const auto it = object.find(key);
    if (it == object.end()) return;
    if (!valid || !it->is_number()) return set(name, std::monostate{});
    set(name, it->get<double>());
  }
  void boolean(const std::string& name, const json& object, const char* key) {
    const auto it = object.find(key);
    if (it == object.end()) return;
    set(name, it->is_boolean() ? Value(it->get<bool>()) : Value(std::monostate{}));
  }
  void string(const std::string& name, const json& object, const char* key) {
    const auto it = object.find(key);
    if (it == object.end()) return;
    set(name, it->is_string() ? Value(it->get<std::string>()) : Value(std::monostate{}));
  }

 private:
  const Catalogue& catalogue_;
  std::uint64_t t_ms_;
  MapResult& out_;
};

std::uint64_t event_ms(const json& doc, const char* key, double now_s) {
  const auto it = doc.find(key);
  if (it != doc.end() && it->is_number() && std::isfinite(it->get<double>())) return to_ms(it->get<double>());
  return to_ms(now_s);
}

bool valid_flag(const json& doc, const char* key = "valid") {
  const auto it = doc.find(key);
  return it == doc.end() || (it->is_boolean() && it->get<bool>());
}

void map_groove(const json& doc, const std::string& stem, Updates& u, int harmonic_count) {
  const bool valid = valid_flag(doc);
  const auto list = doc.find("harmonics");
  for (int n = 1; n <= harmonic_count; ++n) {
    const std::string base = stem + "/harmonic/" + std::to_string(n) + "/";
    const json* h = nullptr;
    if (valid && list != doc.end() && list->is_array())
      for (const json& e : *list)
        if (e.is_object() && e.value("n", -1) == n) h = &e;
    if (!h) {
      u.set(base + "amplitude_mm", std::monostate{});
      u.set(base + "phase_deg", std::monostate{});
      continue;
    }
    u.number(base + "amplitude_mm", *h, "amplitude_mm");
    u.number(base + "phase_deg", *h, "phase_deg");
  }
}

void map_modal(const json& doc, int k, Updates& u, double min_excitation_mm) {
  const std::string base = "catenary/" + std::to_string(k) + "/";
  const bool valid = valid_flag(doc);
  const auto f = doc.find("f_hz");
  if (valid && f != doc.end() && f->is_array() && !f->empty() && (*f)[0].is_number())
    u.set(base + "f1_hz", (*f)[0].get<double>());
  else
    u.set(base + "f1_hz", std::monostate{});
  // The smallest |margin| of a mode whose neighbouring harmonic is present (as the alarm).
  std::optional<double> margin;
  const auto modes = doc.find("modes");
  if (valid && modes != doc.end() && modes->is_array()) {
    for (const json& m : *modes) {
      if (!m.is_object()) continue;
      auto amp = [&](const char* key) {
        const auto it = m.find(key);
        return it != m.end() && it->is_number() ? it->get<double>() : 0.0;
      };
      const auto pct = m.find("margin_pct");
      if (pct == m.end() || !pct->is_number()) continue;
      if (std::max(amp("sheave_amplitude_mm"), amp("drum_amplitude_mm")) < min_excitation_mm) continue;
      const double a = std::abs(pct->get<double>());
      if (!margin || a < *margin) margin = a;
    }
  }
  u.set(base + "resonance_margin_pct", margin ? Value(*margin) : Value(std::monostate{}));
}

void map_alarm_state(const alarm::AlarmId& id, const json* doc, Updates& u) {
  const std::string base = alarm_prefix(id);
  if (!doc) {  // cleared
    for (const char* leaf : {"active", "acked", "shelved", "severity", "state", "value", "event_id"})
      u.set(base + leaf, std::monostate{});
    return;
  }
  u.boolean(base + "active", *doc, "active");
  u.boolean(base + "acked", *doc, "acked");
  u.boolean(base + "shelved", *doc, "shelved");
  u.string(base + "severity", *doc, "severity");
  u.string(base + "state", *doc, "state");
  u.number(base + "value", *doc, "value");
  const auto e = doc->find("event_id");
  if (e != doc->end()) u.set(base + "event_id", e->is_number_unsigned() ? Value(e->get<std::uint64_t>()) : Value(std::monostate{}));
}

}  // namespace

std::uint64_t to_ms(double t_s) {
  if (!(t_s > 0)) return 0;
  return static_cast<std::uint64_t>(std::llround(t_s * 1000.0));
}

CatalogueSpec catalogue_spec(int rope_count, int harmonic_count, bool drum,
                             const std::vector<alarm::AlarmRule>& rules, double resonance_min_excitation_mm) {
  CatalogueSpec s;
  s.rope_count = rope_count;
  s.harmonic_count = harmonic_count;
  s.drum = drum;
  s.resonance_min_excitation_mm = resonance_min_excitation_mm;
  for (const alarm::AlarmRule& r : rules) s.alarms.push_back({r.id, r.unit});
  return s;
}

void Catalogue::add(std::string name, DataType type, std::string unit, bool writable) {
  const bool fresh = by_name_.emplace(name, metrics_.size()).second;
  assert(fresh && "two metrics of one name");
  (void)fresh;
  metrics_.push_back({std::move(name), metrics_.size() + 1, type, std::move(unit), writable});
}

Catalogue Catalogue::build(const CatalogueSpec& spec) {
  assert(spec.rope_count >= 1 && spec.harmonic_count >= 0);
  Catalogue c;
  c.spec_ = spec;
  c.add("winder/operating_state", DataType::kString, "");
  c.add("winder/speed_m_per_s", DataType::kDouble, "m/s");
  c.add("winder/rotation_hz", DataType::kDouble, "Hz");
  for (int k = 1; k <= spec.rope_count; ++k) {
    const std::string rope = "rope/" + std::to_string(k) + "/";
    c.add(rope + "tension_n", DataType::kDouble, "N");
    c.add(rope + "imbalance", DataType::kDouble, "");
    c.add(rope + "imbalance_min", DataType::kDouble, "");
    c.add(rope + "imbalance_max", DataType::kDouble, "");
  }
  for (int k = 1; k <= spec.rope_count; ++k) {
    const std::string cat = "catenary/" + std::to_string(k) + "/";
    c.add(cat + "f1_hz", DataType::kDouble, "Hz");
    c.add(cat + "resonance_margin_pct", DataType::kDouble, "%");
    c.add(cat + "predicted_max_mm", DataType::kDouble, "mm");
  }
  auto grooves = [&](const std::string& stem) {
    for (int n = 1; n <= spec.harmonic_count; ++n) {
      const std::string h = stem + "/harmonic/" + std::to_string(n) + "/";
      c.add(h + "amplitude_mm", DataType::kDouble, "mm");
      c.add(h + "phase_deg", DataType::kDouble, "deg");
    }
  };
  for (int k = 1; k <= spec.rope_count; ++k) grooves("sheave/" + std::to_string(k));
  if (spec.drum) grooves("drum");
  for (const AlarmEntry& a : spec.alarms) {
    const std::string base = alarm_prefix(a.id);
    c.add(base + "active", DataType::kBoolean, "");
    c.add(base + "acked", DataType::kBoolean, "");
    c.add(base + "shelved", DataType::kBoolean, "");
    c.add(base + "severity", DataType::kString, "");
    c.add(base + "state", DataType::kString, "");
    c.add(base + "value", DataType::kDouble, a.unit);
    c.add(base + "event_id", DataType::kUInt64, "");
    c.add(base + "ack", DataType::kBoolean, "", true);
    c.add(base + "shelve_s", DataType::kDouble, "s", true);
    c.add(base + "unshelve", DataType::kBoolean, "", true);
  }
  c.add("command/last_reply", DataType::kString, "");
  return c;
}

std::optional<size_t> Catalogue::index(std::string_view name) const {
  const auto it = by_name_.find(std::string(name));
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

std::optional<size_t> Catalogue::index_of_alias(std::uint64_t alias) const {
  if (alias < 1 || alias > metrics_.size()) return std::nullopt;
  return static_cast<size_t>(alias - 1);
}

MapResult map_message(const Catalogue& catalogue, const wire::OutMessage& m, double now_s) {
  MapResult out;
  using wire::Kind;
  const std::string_view path = m.path;
  const bool alarm_state = m.kind == Kind::kAlarmState;
  const bool mapped_kind = alarm_state || m.kind == Kind::kEstimate || m.kind == Kind::kPrediction ||
                           m.kind == Kind::kReply;
  if (!mapped_kind) return out;

  std::optional<alarm::AlarmId> id;
  if (alarm_state) {
    std::string error;
    if (path.substr(0, 6) != "alarm/" || !(id = alarm::parse_id(std::string(path.substr(6)), &error))) {
      out.problem = "alarm state on \"" + std::string(path) + "\": " + (error.empty() ? "not alarm/<type>/<subject>" : error);
      return out;
    }
    if (!catalogue.index(alarm_prefix(*id) + "active")) {
      out.problem = "alarm " + id->text() + " is not in the catalogue of the birth (a configuration without it?)";
      return out;
    }
    if (m.payload.empty()) {
      Updates u(catalogue, to_ms(now_s), out);
      map_alarm_state(*id, nullptr, u);
      return out;
    }
  }
  const json doc = json::parse(m.payload, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    out.problem = std::string(wire::kind_name(m.kind)) + " on \"" + std::string(path) + "\": payload is not a JSON object";
    return out;
  }

  if (alarm_state) {
    Updates u(catalogue, event_ms(doc, "updated", now_s), out);
    map_alarm_state(*id, &doc, u);
    return out;
  }
  Updates u(catalogue, event_ms(doc, "t", now_s), out);
  if (m.kind == Kind::kReply) {
    if (path == "event/command") u.set("command/last_reply", m.payload);
    return out;
  }
  if (path == "estimate/rotation") {
    const bool valid = valid_flag(doc);
    u.string("winder/operating_state", doc, "state");
    u.number("winder/speed_m_per_s", doc, "speed_m_per_s", valid);
    u.number("winder/rotation_hz", doc, "rotation_hz", valid);
  } else if (path == "estimate/tension") {
    const bool valid = valid_flag(doc);
    const auto ropes = doc.find("ropes");
    if (ropes == doc.end() || !ropes->is_array()) return out;
    for (const json& r : *ropes) {
      if (!r.is_object() || !r.contains("rope") || !r["rope"].is_number_integer()) continue;
      const std::string base = "rope/" + std::to_string(r["rope"].get<int>()) + "/";
      u.number(base + "tension_n", r, "tension_n", valid);
      u.number(base + "imbalance", r, "imbalance", valid);
      u.number(base + "imbalance_min", r, "imbalance_min", valid);
      u.number(base + "imbalance_max", r, "imbalance_max", valid);
    }
  } else if (path == "estimate/groove/drum") {
    map_groove(doc, "drum", u, catalogue.spec().harmonic_count);
  } else if (path.substr(0, 15) == "estimate/groove") {
    if (const auto k = numbered(path, "estimate/groove/sheave-"))
      map_groove(doc, "sheave/" + std::to_string(*k), u, catalogue.spec().harmonic_count);
  } else if (const auto k = numbered(path, "estimate/modal/catenary-")) {
    map_modal(doc, *k, u, catalogue.spec().resonance_min_excitation_mm);
  } else if (const auto c = numbered(path, "prediction/catenary-")) {
    u.number("catenary/" + std::to_string(*c) + "/predicted_max_mm", doc, "max_amplitude_mm", valid_flag(doc, "ok"));
  }
  return out;
}

}  // namespace catenary::sparkplug
