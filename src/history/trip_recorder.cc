#include "catenary/history/trip_recorder.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include <nlohmann/json.hpp>

namespace catenary::history {

using nlohmann::json;

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::optional<double> number(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::string> text(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

bool flag(const json& j, const char* key, bool fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_boolean() ? it->get<bool>() : fallback;
}

// "catenary-3" after `prefix` -> 3; nullopt unless a number 1..999.
std::optional<int> index_after(const std::string& path, const std::string& prefix) {
  if (path.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string rest = path.substr(prefix.size());
  if (rest.empty() || rest.size() > 3 || rest[0] == '0') return std::nullopt;
  int k = 0;
  for (char c : rest) {
    if (c < '0' || c > '9') return std::nullopt;
    k = k * 10 + (c - '0');
  }
  return k;
}

bool in(double t, double from, double to) { return t >= from && t <= to; }

struct Mean {
  double sum = 0;
  int n = 0;
  void add(std::optional<double> v) {
    if (v) sum += *v, ++n;
  }
  std::optional<double> value() const { return n ? std::optional<double>(sum / n) : std::nullopt; }
};

struct Extreme {
  std::optional<double> v;
  void min(std::optional<double> x) {
    if (x && (!v || *x < *v)) v = x;
  }
  void max(std::optional<double> x) {
    if (x && (!v || *x > *v)) v = x;
  }
};

}  // namespace

std::string RecorderOptions::check() const {
  if (!(std::isfinite(min_excitation_mm) && min_excitation_mm >= 0))
    return "recorder min_excitation_mm: expected a number >= 0";
  if (!(std::isfinite(max_buffer_s) && max_buffer_s >= 60)) return "recorder max_buffer_s: expected a number >= 60";
  return {};
}

std::optional<TripEvent> parse_trip_event(const std::string& payload, std::string* error) {
  auto refuse = [&](const std::string& why) -> std::optional<TripEvent> {
    if (error) *error = why;
    return std::nullopt;
  };
  const json j = json::parse(payload, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return refuse("not a JSON object");
  TripEvent e;
  const auto start = number(j, "start_t"), end = number(j, "end_t");
  if (!start || !end) return refuse("\"start_t\" and \"end_t\" must be numbers (epoch s)");
  if (*end < *start) return refuse("\"end_t\" is before \"start_t\"");
  e.start_t_s = *start;
  e.end_t_s = *end;
  e.cruise_start_t_s = number(j, "cruise_start_t");
  e.cruise_end_t_s = number(j, "cruise_end_t");
  if (e.cruise_start_t_s && e.cruise_end_t_s && *e.cruise_end_t_s < *e.cruise_start_t_s)
    return refuse("\"cruise_end_t\" is before \"cruise_start_t\"");
  e.direction = text(j, "direction");
  if (e.direction && *e.direction != "up" && *e.direction != "down")
    return refuse("\"direction\" must be \"up\", \"down\" or null");
  e.load = text(j, "load");
  if (e.load && *e.load != "empty" && *e.load != "full") return refuse("\"load\" must be \"empty\", \"full\" or null");
  e.cruise_speed_m_per_s = number(j, "cruise_speed_m_per_s");
  e.accel_m_per_s2 = number(j, "accel_m_per_s2");
  e.decel_m_per_s2 = number(j, "decel_m_per_s2");
  e.distance_m = number(j, "distance_m");
  e.source = text(j, "source").value_or("");
  e.degraded = text(j, "degraded");
  return e;
}

std::optional<AlarmEventRecord> parse_alarm_event(const std::string& payload, std::string* error) {
  const json j = json::parse(payload, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    if (error) *error = "not a JSON object";
    return std::nullopt;
  }
  const auto id = j.find("id");
  const auto t = number(j, "t");
  if (id == j.end() || !id->is_number_unsigned() || !t || !text(j, "type") || !text(j, "subject")) {
    if (error) *error = "an alarm transition needs \"id\", \"t\", \"type\" and \"subject\"";
    return std::nullopt;
  }
  AlarmEventRecord a;
  a.event_id = id->get<std::uint64_t>();
  a.installation_id = text(j, "installation_id").value_or("");
  if (const auto run = j.find("run"); run != j.end() && run->is_number_unsigned()) a.run = run->get<std::int64_t>();
  a.t_s = *t;
  a.type = *text(j, "type");
  a.subject = *text(j, "subject");
  a.from = text(j, "from").value_or("");
  a.to = text(j, "to").value_or("");
  a.cause = text(j, "cause").value_or("");
  a.severity = text(j, "severity").value_or("");
  a.value = number(j, "value");
  a.limit = number(j, "limit");
  a.unit = text(j, "unit").value_or("");
  a.message = text(j, "message").value_or("");
  return a;
}

TripRecorder::TripRecorder(RecorderOptions options) : options_(options) {}

void TripRecorder::bad(const std::string& path, const std::string& why) {
  ++counters_.bad;
  last_problem_ = path + ": " + why;
}

std::optional<TripRecord> TripRecorder::on_message(const wire::OutMessage& m) {
  switch (m.kind) {
    case wire::Kind::kEstimate: read_estimate(m); break;
    case wire::Kind::kPrediction: read_prediction(m); break;
    case wire::Kind::kAlarmEvent: {
      ++counters_.messages;
      std::string why;
      if (auto a = parse_alarm_event(m.payload, &why)) {
        newest_t_s_ = std::max(newest_t_s_, a->t_s);
        alarms_.push_back(std::move(*a));
      } else {
        bad(m.path, why);
      }
      break;
    }
    case wire::Kind::kTrip: {
      ++counters_.messages;
      std::string why;
      auto e = parse_trip_event(m.payload, &why);
      if (!e) {
        bad(m.path, why);
        return std::nullopt;
      }
      newest_t_s_ = std::max(newest_t_s_, e->end_t_s);
      TripRecord r = finish(*e);
      ++counters_.trips;
      return r;
    }
    default: ++counters_.ignored; return std::nullopt;
  }
  forget_before(newest_t_s_ - options_.max_buffer_s);
  return std::nullopt;
}

void TripRecorder::read_estimate(const wire::OutMessage& m) {
  const std::string& p = m.path;
  const bool tension = p == "estimate/tension";
  const auto modal = index_after(p, "estimate/modal/catenary-");
  const auto sheave = index_after(p, "estimate/groove/sheave-");
  const bool drum = p == "estimate/groove/drum";
  const auto transverse = index_after(p, "estimate/transverse/catenary-");
  if (!tension && !modal && !sheave && !drum && !transverse) {
    ++counters_.ignored;
    return;
  }
  ++counters_.messages;
  const json j = json::parse(m.payload, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad(p, "not a JSON object");
  const auto t = number(j, "t");
  if (!t) return bad(p, "no \"t\"");
  newest_t_s_ = std::max(newest_t_s_, *t);
  if (!flag(j, "valid", true)) return;  // an estimate that is not valid carries nothing

  if (tension) {
    if (auto mean = number(j, "mean_tension_n")) mean_tension_.push_back({*t, *mean});
    const auto ropes = j.find("ropes");
    if (ropes == j.end() || !ropes->is_array()) return bad(p, "no \"ropes\" array");
    for (const json& r : *ropes) {
      if (!r.is_object()) continue;
      const auto k = number(r, "rope");
      if (!k || *k < 1) continue;
      tension_.push_back({*t, static_cast<int>(*k), number(r, "imbalance"), number(r, "imbalance_min"),
                          number(r, "imbalance_max"), number(r, "tension_n")});
    }
  } else if (modal) {
    std::optional<double> f1, f2, margin;
    if (const auto f = j.find("f_hz"); f != j.end() && f->is_array()) {
      if (f->size() > 0 && (*f)[0].is_number()) f1 = (*f)[0].get<double>();
      if (f->size() > 1 && (*f)[1].is_number()) f2 = (*f)[1].get<double>();
    }
    if (const auto modes = j.find("modes"); modes != j.end() && modes->is_array()) {
      for (const json& md : *modes) {
        if (!md.is_object()) continue;
        const double present = std::max(number(md, "sheave_amplitude_mm").value_or(0), number(md, "drum_amplitude_mm").value_or(0));
        const auto pct = number(md, "margin_pct");
        if (!pct || present < options_.min_excitation_mm) continue;
        if (!margin || std::abs(*pct) < *margin) margin = std::abs(*pct);
      }
    }
    modal_.push_back({*t, *modal, f1, f2, margin, std::nullopt});
  } else if (sheave || drum) {
    GrooveSample g{*t, drum ? std::string("drum") : "sheave-" + std::to_string(*sheave),
                   number(j, "deflection_amplitude_mm"), number(j, "limit_mm"), {}};
    if (const auto hs = j.find("harmonics"); hs != j.end() && hs->is_array()) {
      for (const json& h : *hs) {
        if (!h.is_object()) continue;
        const auto n = number(h, "n");
        const auto a = number(h, "amplitude_mm");
        if (!n || !a || *n < 1) continue;
        g.harmonics.push_back({g.wheel, static_cast<int>(*n), *a, number(h, "phase_deg")});
      }
    }
    grooves_.push_back(std::move(g));
  } else if (transverse) {
    measured_.push_back({*t, *transverse, number(j, "amplitude_mm"), std::nullopt, std::nullopt, std::nullopt});
  }
}

void TripRecorder::read_prediction(const wire::OutMessage& m) {
  const std::string& p = m.path;
  const auto k = index_after(p, "prediction/catenary-");
  const bool collision = p.compare(0, 30, "prediction/collision/catenary-") == 0;
  if (!k && !collision) {
    ++counters_.ignored;
    return;
  }
  ++counters_.messages;
  const json j = json::parse(m.payload, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad(p, "not a JSON object");
  const auto t = number(j, "t");
  if (!t) return bad(p, "no \"t\"");
  newest_t_s_ = std::max(newest_t_s_, *t);
  if (collision) {
    if (auto s = number(j, "clear_spacing_mm")) clear_spacing_.push_back({*t, *s});
    return;
  }
  if (!flag(j, "ok", true)) return;
  predicted_.push_back({*t, *k, number(j, "max_amplitude_mm"), std::nullopt, std::nullopt, std::nullopt});
}

void TripRecorder::forget_before(double t_s) {
  auto drop = [t_s](auto& q) {
    while (!q.empty() && q.front().t_s < t_s) q.pop_front();
  };
  drop(tension_);
  drop(mean_tension_);
  drop(modal_);
  drop(grooves_);
  drop(predicted_);
  drop(measured_);
  drop(clear_spacing_);
  drop(alarms_);
}

TripRecord TripRecorder::finish(const TripEvent& e) {
  TripRecord r;
  r.trip = e;
  const double t0 = e.start_t_s, t1 = e.end_t_s;
  const bool has_cruise = e.cruise_start_t_s && e.cruise_end_t_s;
  const double c0 = has_cruise ? *e.cruise_start_t_s : 0, c1 = has_cruise ? *e.cruise_end_t_s : -1;
  auto at_cruise = [&](double t) { return has_cruise && in(t, c0, c1); };

  struct RopeAgg {
    Mean b, tension, f1, f2;
    Extreme b_min, b_max, margin, predicted, measured;
  };
  std::map<int, RopeAgg> ropes;
  for (const auto& s : tension_) {
    if (!in(s.t_s, t0, t1)) continue;
    RopeAgg& a = ropes[s.rope];
    a.b.add(s.a);
    a.b_min.min(s.b);
    a.b_max.max(s.c);
    if (at_cruise(s.t_s)) a.tension.add(s.d);
  }
  Mean mean_tension;
  for (const auto& s : mean_tension_)
    if (at_cruise(s.t_s)) mean_tension.add(s.value);
  r.mean_tension_n = mean_tension.value();
  for (const auto& s : modal_) {
    if (!in(s.t_s, t0, t1)) continue;
    RopeAgg& a = ropes[s.rope];
    if (!at_cruise(s.t_s)) continue;
    a.f1.add(s.a);
    a.f2.add(s.b);
    a.margin.min(s.c);
  }
  for (const auto& s : predicted_)
    if (in(s.t_s, t0, t1)) ropes[s.rope].predicted.max(s.a);
  for (const auto& s : measured_)
    if (in(s.t_s, t0, t1)) ropes[s.rope].measured.max(s.a);
  for (const auto& [k, a] : ropes) {
    RopeRecord p;
    p.rope = k;
    p.b_mean = a.b.value();
    p.b_min = a.b_min.v;
    p.b_max = a.b_max.v;
    p.tension_mean_n = a.tension.value();
    p.f1_hz = a.f1.value();
    p.f2_hz = a.f2.value();
    p.resonance_margin_pct = a.margin.v;
    p.predicted_max_mm = a.predicted.v;
    p.measured_max_mm = a.measured.v;
    r.ropes.push_back(p);
  }
  for (const auto& s : clear_spacing_)
    if (in(s.t_s, t0, t1)) r.clear_spacing_mm = s.value;

  // Grooves at cruise: mean deflection and a_n, circular mean of phi_n.
  struct WheelAgg {
    Mean deflection;
    std::optional<double> limit;
    std::map<int, std::pair<Mean, std::pair<double, double>>> harmonics;  // n -> (a_n, (sum sin, sum cos))
    bool seen = false;
  };
  std::map<std::pair<int, std::string>, WheelAgg> wheels;  // (drum last, by number), name
  for (const auto& g : grooves_) {
    if (!at_cruise(g.t_s)) continue;
    const int order = g.wheel == "drum" ? 1000000 : std::atoi(g.wheel.c_str() + 7);
    WheelAgg& w = wheels[{order, g.wheel}];
    w.seen = true;
    w.deflection.add(g.deflection_mm);
    if (g.limit_mm) w.limit = g.limit_mm;
    for (const HarmonicRecord& h : g.harmonics) {
      auto& [amp, sc] = w.harmonics[h.order];
      amp.add(h.amplitude_mm);
      if (h.phase_deg) {
        sc.first += std::sin(*h.phase_deg * kDegToRad);
        sc.second += std::cos(*h.phase_deg * kDegToRad);
      }
    }
  }
  for (const auto& [key, w] : wheels) {
    r.wheels.push_back({key.second, w.deflection.value(), w.limit});
    for (const auto& [n, hs] : w.harmonics) {
      const auto& [amp, sc] = hs;
      std::optional<double> phase;
      if (sc.first != 0 || sc.second != 0) phase = std::atan2(sc.first, sc.second) / kDegToRad;
      r.harmonics.push_back({key.second, n, amp.value().value_or(0), phase});
    }
  }

  for (const auto& a : alarms_) {
    if (in(a.t_s, t0, t1)) r.alarms.push_back(a);
    else if (a.t_s < t0) r.alarms_before.push_back(a);
  }
  // What belongs to this trip (or came before it) is done with.
  auto drop_through = [t1](auto& q) {
    std::erase_if(q, [t1](const auto& s) { return s.t_s <= t1; });
  };
  drop_through(tension_);
  drop_through(mean_tension_);
  drop_through(modal_);
  drop_through(grooves_);
  drop_through(predicted_);
  drop_through(measured_);
  drop_through(clear_spacing_);
  drop_through(alarms_);
  return r;
}

}  // namespace catenary::history
