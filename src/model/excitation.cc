#include "catenary/model/excitation.h"

#include <algorithm>
#include <cmath>

namespace catenary::model {

GrooveExcitation::GrooveExcitation(std::vector<Harmonic> harmonics)
    : harmonics_(std::move(harmonics)) {
  for (const Harmonic& h : harmonics_) max_order_ = std::max(max_order_, h.order);
}

GrooveMotion GrooveExcitation::at(double theta, double rate, double accel) const {
  GrooveMotion m;
  for (const Harmonic& h : harmonics_) {
    const double n = h.order;
    const double arg = n * theta + h.phase_rad;
    const double s = std::sin(arg);
    const double c = std::cos(arg);
    m.displacement_m += h.amplitude_m * s;
    m.velocity_m_per_s += h.amplitude_m * n * rate * c;
    m.accel_m_per_s2 += h.amplitude_m * (n * accel * c - (n * rate) * (n * rate) * s);
  }
  return m;
}

}  // namespace catenary::model
