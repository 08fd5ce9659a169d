#include "catenary/model/excitation.h"

namespace catenary::model {

GrooveExcitation::GrooveExcitation(std::vector<Harmonic> harmonics)
    : harmonics_(std::move(harmonics)) {
  for (const Harmonic& h : harmonics_) {
    max_order_ = std::max(max_order_, h.order);
    sin_phase_.push_back(std::sin(h.phase_rad));
    cos_phase_.push_back(std::cos(h.phase_rad));
  }
}

}  // namespace catenary::model
