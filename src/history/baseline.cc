#include "catenary/history/baseline.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "catenary/history/store.h"
#include "catenary/wire/command.h"

namespace catenary::history {

namespace {

struct Mean {
  double sum = 0;
  int n = 0;
  void add(const std::optional<double>& v) {
    if (v) sum += *v, ++n;
  }
  std::optional<double> value() const { return n ? std::optional<double>(sum / n) : std::nullopt; }
};

std::optional<double> minus(const std::optional<double>& a, const std::optional<double>& b) {
  if (!a || !b) return std::nullopt;
  return *a - *b;
}

nlohmann::json number_or_null(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

Fingerprint fingerprint(const std::vector<TripRecord>& trips) {
  Fingerprint f;
  struct RopeMeans {
    Mean b, tension, f1, margin, predicted;
  };
  std::map<int, RopeMeans> ropes;
  std::map<std::pair<std::string, int>, Mean> harmonics;
  for (const TripRecord& t : trips) {
    f.trips.push_back(t.id);
    for (const RopeRecord& r : t.ropes) {
      RopeMeans& m = ropes[r.rope];
      m.b.add(r.b_mean);
      m.tension.add(r.tension_mean_n);
      m.f1.add(r.f1_hz);
      m.margin.add(r.resonance_margin_pct);
      m.predicted.add(r.predicted_max_mm);
    }
    for (const HarmonicRecord& h : t.harmonics) harmonics[{h.wheel, h.order}].add(h.amplitude_mm);
  }
  for (const auto& [k, m] : ropes)
    f.ropes[k] = {m.b.value(), m.tension.value(), m.f1.value(), m.margin.value(), m.predicted.value()};
  for (const auto& [key, m] : harmonics) f.harmonics[key] = *m.value();
  return f;
}

Comparison compare(const TripRecord& trip, const Fingerprint& base) {
  Comparison c;
  c.trip_id = trip.id;
  for (const RopeRecord& r : trip.ropes) {
    const auto it = base.ropes.find(r.rope);
    RopeDifference d;
    d.rope = r.rope;
    if (it != base.ropes.end()) {
      const RopeFingerprint& b = it->second;
      d.b = minus(r.b_mean, b.b_mean);
      d.tension_n = minus(r.tension_mean_n, b.tension_mean_n);
      if (d.tension_n && b.tension_mean_n && *b.tension_mean_n != 0) d.tension_pct = 100 * *d.tension_n / *b.tension_mean_n;
      d.f1_hz = minus(r.f1_hz, b.f1_hz);
      d.resonance_margin_pct = minus(r.resonance_margin_pct, b.resonance_margin_pct);
      d.predicted_max_mm = minus(r.predicted_max_mm, b.predicted_max_mm);
    }
    c.ropes.push_back(d);
  }
  for (const HarmonicRecord& h : trip.harmonics) {
    const auto it = base.harmonics.find({h.wheel, h.order});
    if (it != base.harmonics.end()) c.harmonics.push_back({h.wheel, h.order, h.amplitude_mm - it->second});
  }
  return c;
}

std::string baseline_command(Store& store, std::string_view payload, double now_s) {
  using nlohmann::json;
  json reply = {{"command", "history/baseline"}, {"t", number_or_null(now_s)}};
  auto refuse = [&](const std::string& why) {
    reply["ok"] = false;
    reply["reason"] = why;
    return reply.dump(-1, ' ', false, json::error_handler_t::replace);
  };
  const wire::ParsedBaselineCommand parsed = wire::parse_baseline_command(payload);
  if (!parsed.command) return refuse(parsed.refusal);
  const std::int64_t* from = &parsed.command->from_trip;
  const std::int64_t* to = &parsed.command->to_trip;
  const std::string& by = parsed.command->by;
  const std::vector<std::int64_t> ids = store.set_baseline(*from, *to, by, "command", now_s);
  if (ids.empty()) return refuse(store.error());
  reply["ok"] = true;
  reply["from_trip"] = *from;
  reply["to_trip"] = *to;
  reply["trips"] = ids;
  reply["by"] = by;
  return reply.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace catenary::history
