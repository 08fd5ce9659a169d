#include "catenary/estimate/modal_state.h"

#include <cmath>

#include "catenary/model/natural_frequencies.h"

namespace catenary::estimate {
namespace {

std::optional<double> amplitude_of(const HarmonicEstimate* h, int m) {
  if (!h || !h->valid) return std::nullopt;
  const Harmonic* a = h->harmonic(m);
  if (!a) return std::nullopt;
  return a->amplitude_mm;
}

}  // namespace

ModalState modal_state(const model::HoistParameters& hoist, const TensionEstimate& tension,
                       double speed, double rotation_hz, RotationSource source,
                       std::span<const HarmonicEstimate> sheaves, const HarmonicEstimate* drum,
                       const ModalOptions& o) {
  ModalState s;
  s.speed_m_per_s = speed;
  s.rotation_hz = rotation_hz;
  s.rotation_source = source;
  if (!tension.valid) {
    s.reason = "no valid tension estimate: " + tension.reason;
    return s;
  }
  if (!std::isfinite(speed) || !(std::isfinite(rotation_hz) && rotation_hz >= 0)) {
    s.reason = "speed or rotation frequency is not a finite number";
    return s;
  }
  for (std::size_t k = 0; k < tension.tension_n.size(); ++k) {
    CatenaryModalState c;
    c.catenary = int(k) + 1;
    c.tension_n = tension.tension_n[k];
    c.natural_hz = model::exact_natural_frequencies_hz(o.mode_count, c.tension_n, speed,
                                                      hoist.main_rope_density_kg_per_m,
                                                      hoist.catenary_length_m);
    const model::ResonanceMap map = model::resonance_map(c.natural_hz, rotation_hz, o.max_harmonic);
    const HarmonicEstimate* sheave = k < sheaves.size() ? &sheaves[k] : nullptr;
    for (const auto& pair : map.nearest_per_mode) {
      c.modes.push_back({pair, amplitude_of(sheave, pair.harmonic), amplitude_of(drum, pair.harmonic)});
      if (std::abs(pair.relative_margin) < std::abs(c.modes[c.closest].pair.relative_margin))
        c.closest = c.modes.size() - 1;
    }
    s.catenaries.push_back(std::move(c));
  }
  s.valid = rotation_hz > 0;
  if (!s.valid) s.reason = "the wheels are not turning: no excitation harmonics";
  return s;
}

}  // namespace catenary::estimate
