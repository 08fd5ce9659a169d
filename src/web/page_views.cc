#include "catenary/web/page_views.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "catenary/alarm/alarm_id.h"
#include "catenary/model/tension.h"

namespace catenary::web {

namespace {

using nlohmann::json;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::optional<double> num(const json& j, const char* key) {
  if (!j.is_object()) return std::nullopt;
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

json or_null(const std::optional<double>& v) { return v ? json(*v) : json(); }

const json* rope_entry(const json& tension, int k) {
  if (!tension.contains("ropes") || !tension["ropes"].is_array()) return nullptr;
  for (const json& r : tension["ropes"])
    if (r.is_object() && r.value("rope", 0) == k) return &r;
  return nullptr;
}

// The groove's harmonics at or above min_mm (SI for the model), from estimate/groove/<g>.
std::vector<model::Harmonic> groove_harmonics(const std::optional<json>& groove, double min_mm) {
  std::vector<model::Harmonic> out;
  if (!groove || !groove->value("valid", false) || !(*groove)["harmonics"].is_array()) return out;
  for (const json& h : (*groove)["harmonics"]) {
    const auto a = num(h, "amplitude_mm");
    if (!h.is_object() || !h.contains("n") || !h["n"].is_number_integer() || !a || *a < min_mm) continue;
    out.push_back({h["n"].get<int>(), *a * 1e-3, num(h, "phase_deg").value_or(0) * kDegToRad});
  }
  return out;
}

json rule_limits(const config::DaemonConfig& d, const alarm::AlarmId& id) {
  for (const auto& r : d.monitor.rules) {
    if (!(r.id == id)) continue;
    return {{"unit", r.unit}, {"warning", or_null(r.warning)}, {"alarm", or_null(r.alarm)},
            {"critical", or_null(r.critical)}};
  }
  return nullptr;
}

std::string rounded(double v, double step) {
  char text[48];
  std::snprintf(text, sizeof text, "%.0f", std::round(v / step));
  return text;
}

}  // namespace

json hoist_summary(const config::DaemonConfig& d) {
  const auto& h = d.monitor.hoist;
  json limits = json::object();
  for (const auto& [type, id] : std::vector<std::pair<std::string, alarm::AlarmId>>{
           {"collision", alarm::collision_id(1)}, {"amplitude", alarm::amplitude_id(1)},
           {"resonance", alarm::resonance_id(1)}, {"deflection", alarm::sheave_deflection_id(1)},
           {"imbalance", alarm::imbalance_id(1)}})
    limits[type] = rule_limits(d, id);
  return {{"name", h.name}, {"site", h.site}, {"hoist", h.hoist}, {"ropes", h.rope_count()},
          {"catenary_length_m", h.parameters.catenary_length_m}, {"wheel_radius_m", h.parameters.wheel_radius_m},
          {"clear_spacing_mm", h.clear_spacing_m * 1e3},
          {"groove_deflection_limit_mm", h.groove_deflection_limit_m * 1e3},
          {"cruise_speed_m_per_s", h.standard_trip.cruise_speed_m_per_s},
          {"resonance_min_excitation_mm", d.monitor.estimation.resonance_min_excitation_mm}, {"limits", limits}};
}

std::optional<ResonanceInput> resonance_input(const LiveStore& store, const config::DaemonConfig& d, int k,
                                              double* t_s, std::string* why) {
  const std::string modal_suffix = "estimate/modal/catenary-" + std::to_string(k);
  const auto modal = store.get(modal_suffix);
  const auto tension = store.tension_paired_with(modal_suffix);
  if (!modal || !tension) {
    *why = "waiting for estimate/tension and " + modal_suffix;
    return std::nullopt;
  }
  if (!modal->value("valid", false)) {
    *why = modal_suffix + " not valid";
    return std::nullopt;
  }
  const json* rope = rope_entry(*tension, k);
  const auto mean = num(*tension, "mean_tension_n");
  if (!tension->value("valid", false) || !rope || !mean) {
    *why = "estimate/tension not valid: " + tension->value("reason", std::string("no rope ") + std::to_string(k));
    return std::nullopt;
  }
  const auto b = num(*rope, "imbalance");
  const auto speed = num(*modal, "speed_m_per_s");
  const auto rot = num(*modal, "rotation_hz");
  if (!b || !speed) {
    *why = "no imbalance or speed yet";
    return std::nullopt;
  }
  ResonanceInput in;
  in.hoist = d.monitor.hoist.parameters;
  in.mean_tension_n = *mean;
  in.speed_m_per_s = *speed;
  in.rotation_hz = rot.value_or(0);
  in.b_now = *b;
  in.b_min = num(*rope, "imbalance_min").value_or(*b);
  in.b_max = num(*rope, "imbalance_max").value_or(*b);
  const double min_mm = d.monitor.estimation.resonance_min_excitation_mm;
  for (const auto& groove : {"estimate/groove/sheave-" + std::to_string(k), std::string("estimate/groove/drum")})
    for (const auto& h : groove_harmonics(store.get(groove), min_mm)) in.harmonic_orders.push_back(h.order);
  *t_s = num(*modal, "t").value_or(0);
  return in;
}

std::optional<AmplitudeCurveInput> amplitude_input(const LiveStore& store, const config::DaemonConfig& d,
                                                   const WebOptions& web, int k, std::string* key, std::string* why) {
  const auto tension = store.get("estimate/tension");
  const json* rope = tension ? rope_entry(*tension, k) : nullptr;
  if (!tension || !tension->value("valid", false) || !rope) {
    *why = "waiting for a valid estimate/tension";
    return std::nullopt;
  }
  const auto sheave = store.get("estimate/groove/sheave-" + std::to_string(k));
  if (!sheave || !sheave->value("valid", false)) {
    *why = "waiting for a valid estimate/groove/sheave-" + std::to_string(k);
    return std::nullopt;
  }
  const auto b = num(*rope, "imbalance");
  if (!b) {
    *why = "no imbalance yet";
    return std::nullopt;
  }
  AmplitudeCurveInput in;
  in.hoist = d.monitor.hoist.parameters;
  in.trip = d.monitor.hoist.standard_trip;
  const std::string load = (*tension)["load"].is_string() ? (*tension)["load"].get<std::string>() : "";
  in.payload_kg = model::payload_kg(in.hoist, load == "full"    ? model::Load::kFull
                                              : load == "empty" ? model::Load::kEmpty
                                                                : d.monitor.hoist.standard_load);
  const double min_mm = d.monitor.prediction.min_harmonic_mm;
  in.sheave = groove_harmonics(sheave, min_mm);
  in.drum = groove_harmonics(store.get("estimate/groove/drum"), min_mm);
  in.settings.mode_count = d.monitor.prediction.mode_count;
  in.settings.time_step_s = d.monitor.prediction.time_step_s;
  in.settings.damping_ratio = d.monitor.prediction.damping_ratio;
  const double p_a = model::cruise_mean_tension_n(in.hoist, in.trip, in.payload_kg);
  const double c = in.trip.cruise_speed_m_per_s;
  const BRange range = view_range(num(*rope, "imbalance_min").value_or(*b), num(*rope, "imbalance_max").value_or(*b),
                                  in.hoist.main_rope_density_kg_per_m * c * c / p_a);
  // The cache key: the range to 0.01, the load, each harmonic to 0.05 mm and 15 degrees
  // (finer steps move the curve by less than the page can show).
  std::string k_text = "c" + std::to_string(k) + " b" + rounded(range.lo, 0.01) + ".." + rounded(range.hi, 0.01) +
                       " m" + rounded(in.payload_kg, 1);
  for (const auto* list : {&in.sheave, &in.drum}) {
    k_text += list == &in.sheave ? " s" : " d";
    for (const auto& h : *list)
      k_text += " " + std::to_string(h.order) + ":" + rounded(h.amplitude_m * 1e3, 0.05) + "@" +
                rounded(h.phase_rad / kDegToRad, 15);
  }
  *key = k_text;
  in.b = curve_b_values(in, range.lo, range.hi, web.curve_points);
  return in;
}

json resonance_json(const ResonanceView& v) {
  json lines = json::array(), crossings = json::array();
  for (const auto& e : v.excitation) lines.push_back({{"order", e.order}, {"hz", e.hz}});
  for (const auto& c : v.crossings)
    crossings.push_back({{"mode", c.mode}, {"order", c.order}, {"b", c.b}, {"hz", c.hz}});
  return {{"valid", v.valid}, {"range", {v.range.lo, v.range.hi}}, {"b", v.b}, {"f1_hz", v.f1_hz},
          {"f2_hz", v.f2_hz}, {"excitation", lines}, {"crossings", crossings},
          {"band", {v.b_min, v.b_max}},
          {"present", {{"b", v.b_now}, {"f1_hz", v.f1_now_hz}, {"f2_hz", v.f2_now_hz}}}};
}

PageViews::PageViews(const config::DaemonConfig& daemon, const WebOptions& web, const LiveStore& store,
                     CurveWorker& curves)
    : daemon_(daemon), web_(web), store_(store), curves_(curves) {}

json PageViews::views(double now_s) {
  std::lock_guard lock(mu_);
  const std::uint64_t seq = store_.sequence();
  if (seq == built_seq_ && now_s - built_s_ < 2) return cached_;  // curves may have finished
  if (now_s - built_s_ < 0.25 && !cached_.is_null()) return cached_;
  cached_ = build(now_s);
  built_seq_ = seq;
  built_s_ = now_s;
  return cached_;
}

json PageViews::build(double now_s) {
  const int n = daemon_.monitor.hoist.rope_count();
  json resonance = json::array(), amplitude = json::array();
  const double spacing_mm = daemon_.monitor.hoist.clear_spacing_m * 1e3;
  std::vector<std::optional<double>> predicted_mm(static_cast<size_t>(n + 2));
  for (int k = 1; k <= n; ++k)
    if (auto p = store_.get("prediction/catenary-" + std::to_string(k))) predicted_mm[size_t(k)] = num(*p, "max_amplitude_mm");
  for (int k = 1; k <= n; ++k) {
    double t_s = 0;
    std::string why;
    json r = {{"catenary", k}};
    if (auto in = resonance_input(store_, daemon_, k, &t_s, &why)) {
      r.update(resonance_json(resonance_view(*in)));
      r["t"] = t_s;
    } else {
      r["valid"] = false;
      r["reason"] = why;
    }
    resonance.push_back(std::move(r));

    json a = {{"catenary", k}, {"limits", rule_limits(daemon_, alarm::amplitude_id(k))}};
    // The collision limit of this catenary: what it may reach, with its neighbour at that
    // neighbour's predicted maximum, before the sum reaches the collision alarm's share of the
    // clear spacing; the tighter of the two neighbours.
    std::optional<double> share_pct;
    for (const auto& rule : daemon_.monitor.rules)
      if (rule.id.type == alarm::AlarmType::kCollision) {
        share_pct = rule.alarm ? rule.alarm : rule.threshold(rule.lowest_severity());
        break;
      }
    if (share_pct && n > 1) {
      std::optional<double> limit;
      int neighbour = 0;
      for (int j : {k - 1, k + 1}) {
        if (j < 1 || j > n) continue;
        const double l = spacing_mm * *share_pct / 100 - predicted_mm[size_t(j)].value_or(0);
        if (!limit || l < *limit) limit = l, neighbour = j;
      }
      a["collision_limit_mm"] = or_null(limit);
      a["collision_neighbour"] = neighbour;
      a["collision_share_pct"] = *share_pct;
    }
    if (auto p = store_.get("prediction/catenary-" + std::to_string(k))) {
      a["prediction"] = {{"max_amplitude_mm", or_null(num(*p, "max_amplitude_mm"))},
                         {"imbalance_at_max", or_null(num(*p, "imbalance_at_max"))},
                         {"imbalance_band", p->contains("imbalance_band") ? (*p)["imbalance_band"] : json()}};
    }
    std::string key;
    if (auto in = amplitude_input(store_, daemon_, web_, k, &key, &why)) {
      const auto tension = store_.get("estimate/tension");
      const json* rope = tension ? rope_entry(*tension, k) : nullptr;
      if (rope) {
        a["band"] = {or_null(num(*rope, "imbalance_min")), or_null(num(*rope, "imbalance_max"))};
        a["b_now"] = or_null(num(*rope, "imbalance"));
      }
      a["range"] = {in->b.front(), in->b.back()};
      curves_.request(k, key, std::move(*in), now_s, web_.curve_min_interval_s);
    } else {
      a["reason"] = why;
    }
    if (auto c = curves_.cached(k)) {
      json points = json::array();
      for (const auto& p : c->curve.points)
        points.push_back({{"b", p.b}, {"ok", p.ok}, {"max_amplitude_mm", p.ok ? json(p.max_amplitude_mm) : json()},
                          {"f1_hz", p.f1_hz}});
      a["curve"] = {{"ok", c->curve.ok}, {"message", c->curve.message}, {"points", points},
                    {"computed", c->computed_s}, {"took_s", c->took_s}, {"current", c->key == key}};
    }
    a["computing"] = !curves_.pending_key(k).empty();
    amplitude.push_back(std::move(a));
  }
  return {{"resonance", resonance}, {"amplitude", amplitude}};
}

}  // namespace catenary::web
