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
  return j;
}

json collision_prediction_json(double sum_mm, double clear_spacing_mm, double t_s) {
  return {{"t", number_or_null(t_s)},
          {"sum_mm", number_or_null(sum_mm)},
          {"clear_spacing_mm", number_or_null(clear_spacing_mm)},
          {"share_pct", number_or_null(100 * sum_mm / clear_spacing_mm)}};
}

}  // namespace catenary::wire
