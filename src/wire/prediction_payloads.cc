#include "catenary/wire/prediction_payloads.h"

#include "catenary/json/text.h"

namespace catenary::wire {

using nlohmann::json;
using catenary::json::number_or_null;

json prediction_json(const CatenaryPredictionPayload& p, double t_s) {
  json j = {{"t", number_or_null(t_s)},
            {"state_t", number_or_null(p.state_t_s)},
            {"sequence", p.sequence},
            {"ok", p.ok},
            {"message", p.message},
            {"max_amplitude_mm", number_or_null(p.max_amplitude_mm)},
            {"imbalance_at_max", number_or_null(p.imbalance_at_max)},
            {"time_of_max_s", number_or_null(p.time_of_max_s)},
            {"dominant_hz", p.dominant_hz ? number_or_null(*p.dominant_hz) : json()},
            {"f1_hz_at_max", number_or_null(p.f1_hz_at_max)},
            {"runs", p.runs}};
  if (p.imbalance_min && p.imbalance_max)
    j["imbalance_band"] = {number_or_null(*p.imbalance_min), number_or_null(*p.imbalance_max)};
  if (!p.phase_of_max.empty()) j["phase_of_max"] = p.phase_of_max;
  if (p.trip) {
    const PredictedTripPayload& t = *p.trip;
    const model::TripProfile& q = t.profile;
    j["trip"] = {{"index", t.index},
                 {"of", t.count},
                 {"source", t.source},
                 {"name", t.name},
                 {"cruise_speed_m_per_s", number_or_null(q.cruise_speed_m_per_s)},
                 {"acceleration_m_per_s2", number_or_null(q.acceleration_m_per_s2)},
                 {"deceleration_m_per_s2", number_or_null(q.deceleration_m_per_s2)},
                 {"distance_m", number_or_null(q.distance_m)},
                 {"direction", q.direction == model::TripDirection::kDescending ? "down" : "up"},
                 {"load", t.load ? json(*t.load == model::Load::kFull ? "full" : "empty") : json()},
                 {"payload_kg", number_or_null(t.payload_kg)}};
  }
  return j;
}

json collision_prediction_json(double sum_mm, double clear_spacing_mm, double t_s) {
  return {{"t", number_or_null(t_s)},
          {"sum_mm", number_or_null(sum_mm)},
          {"clear_spacing_mm", number_or_null(clear_spacing_mm)},
          {"share_pct", number_or_null(100 * sum_mm / clear_spacing_mm)}};
}

}  // namespace catenary::wire

namespace catenary::wire {

json advisory_json(const AdvisoryPayload& p, const model::SpeedEnvelope& e, double t_s) {
  json rows = json::array();
  for (const model::EnvelopeRow& row : e.rows) {
    json amp = json::array(), worst = json::array(), pair = json::array();
    // +inf (a speed at or past the critical speed of some b of the band) is null.
    for (size_t k = 0; k < row.catenary_max_m.size(); ++k) {
      amp.push_back(number_or_null(row.catenary_max_m[k] * 1e3));
      worst.push_back(number_or_null(row.worst_imbalance[k]));
    }
    for (double s : row.pair_sum_m) pair.push_back(number_or_null(s * 1e3 / p.clear_spacing_mm * 100));
    rows.push_back({{"speed_m_per_s", number_or_null(row.speed_m_per_s)},
                    {"load", row.load == model::Load::kFull ? "full" : "empty"},
                    {"max_amp_mm", amp},
                    {"b_at_max", worst},
                    {"pair_pct", pair},
                    {"within_limits", row.within_limits}});
  }
  json safe = json::array();
  for (const model::SpeedRange& r : e.safe_speeds) safe.push_back({number_or_null(r.from_m_per_s), number_or_null(r.to_m_per_s)});
  json safe_b = json::array();
  for (const model::SafeImbalance& si : e.safe_imbalance) {
    json ranges = json::array();
    for (const auto& [a, b] : si.ranges) ranges.push_back({number_or_null(a), number_or_null(b)});
    safe_b.push_back({{"catenary", si.catenary}, {"ranges", ranges}});
  }
  return {{"t", number_or_null(t_s)},
          {"state_t", number_or_null(p.state_t_s)},
          {"sequence", p.sequence},
          {"ok", e.ok},
          {"message", e.message},
          {"present_speed_m_per_s", number_or_null(p.present_speed_m_per_s)},
          {"clear_spacing_mm", number_or_null(p.clear_spacing_mm)},
          {"collision_warning_pct", number_or_null(p.collision_warning_pct)},
          {"amplitude_warning_mm", number_or_null(p.amplitude_warning_mm)},
          {"catenaries", p.catenaries},
          {"rows", rows},
          {"safe_speeds_m_per_s", safe},
          {"advisory_speed_m_per_s", number_or_null(e.advisory_speed_m_per_s)},
          {"safe_b", safe_b},
          {"trips", e.trips}};
}

}  // namespace catenary::wire
