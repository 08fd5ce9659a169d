#include "catenary/estimate/load_state.h"

#include <cmath>

#include "catenary/model/tension.h"

namespace catenary::estimate {

const char* to_string(LoadSource s) {
  switch (s) {
    case LoadSource::kNone: return "none";
    case LoadSource::kPayloadStream: return "payload";
    case LoadSource::kTension: return "tension";
  }
  return "?";
}

LoadStateEstimate load_from_payload(const model::HoistParameters& h, double payload_kg) {
  LoadStateEstimate r;
  r.source = LoadSource::kPayloadStream;
  r.measured = payload_kg;
  r.expected_full = h.payload_mass_kg;
  if (!std::isfinite(payload_kg) || payload_kg < 0) {
    r.reason = "payload is not a finite mass >= 0 kg";
    return r;
  }
  r.load = payload_kg >= 0.5 * h.payload_mass_kg ? model::Load::kFull : model::Load::kEmpty;
  r.valid = true;
  return r;
}

LoadStateEstimate load_from_tension(const model::HoistParameters& h, double total_n,
                                    OperatingState state, std::optional<double> hanging) {
  LoadStateEstimate r;
  r.source = LoadSource::kTension;
  r.measured = total_n;
  if (!std::isfinite(total_n)) {
    r.reason = "total tension is not a finite number";
    return r;
  }
  if (state != OperatingState::kSteady && state != OperatingState::kStopped) {
    r.reason = "not decidable while the speed changes";
    return r;
  }
  const double l = hanging.value_or(0.5 * h.hoisting_height_m);
  r.expected_empty = h.main_rope_count * model::mean_rope_tension_n(h, 0.0, l, 0.0);
  r.expected_full = h.main_rope_count * model::mean_rope_tension_n(h, h.payload_mass_kg, l, 0.0);
  r.load = std::abs(total_n - r.expected_full) < std::abs(total_n - r.expected_empty)
               ? model::Load::kFull
               : model::Load::kEmpty;
  r.valid = true;
  if (!hanging) r.reason = "hanging length unknown: h/2 assumed";
  return r;
}

}  // namespace catenary::estimate
