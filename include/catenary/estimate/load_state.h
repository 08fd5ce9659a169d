// Load state of the monitored conveyance (empty or loaded): from the payload stream when
// there is one, otherwise from the total rope tension against the hoist's mass model
// (paper Eqs. 3-4).
#pragma once

#include <optional>
#include <string>

#include "catenary/estimate/rotation_tracker.h"
#include "catenary/model/hoist.h"

namespace catenary::estimate {

enum class LoadSource { kNone, kPayloadStream, kTension };
const char* to_string(LoadSource source);

struct LoadStateEstimate {
  bool valid = false;
  std::string reason;
  model::Load load = model::Load::kEmpty;
  LoadSource source = LoadSource::kNone;
  double measured = 0;          // kg (payload stream) or N (total tension)
  double expected_empty = 0;    // the same unit: 0 kg, or n1 P_A empty
  double expected_full = 0;     // the rated payload, or n1 P_A full
};

// Loaded when the payload is at least half the rated payload m_m.
LoadStateEstimate load_from_payload(const model::HoistParameters& hoist, double payload_kg);

// The nearer of n1 P_A(empty) and n1 P_A(full) at the hanging length (Eq. 3 with a = 0),
// decided only at steady speed or at rest (a = 0, else the inertia term would mislead).
// hanging_length_m: from the position stream; when unknown, h/2 is used, which costs little
// when the tail ropes balance the main ropes (n2 rho_w ~ n1 rho; 31.35 vs 31.44 kg/m in the
// paper's hoist) and the reason says so.
LoadStateEstimate load_from_tension(const model::HoistParameters& hoist, double total_tension_n,
                                    OperatingState state,
                                    std::optional<double> hanging_length_m = std::nullopt);

}  // namespace catenary::estimate
