// Modal state of each catenary: natural frequencies f_n from its live tension and speed, the
// nearest excitation harmonic m f_rot with its live amplitude, and the relative margin
// (paper section 4.2: f1 = 1.334 Hz of catenary 4# meets the 1.34 Hz 2nd harmonic at b = 0.86).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/model/hoist.h"
#include "catenary/model/resonance.h"

namespace catenary::estimate {

struct ModeMatch {
  model::ResonancePair pair;                     // f_n, nearest m f_rot, relative margin
  std::optional<double> sheave_amplitude_mm;     // a_m at the catenary's head sheave, if estimated
  std::optional<double> drum_amplitude_mm;       // a_m at the drum, if estimated
};

struct CatenaryModalState {
  int catenary = 0;                  // k, 1-based as on site
  double tension_n = 0;              // T_k used
  std::vector<double> natural_hz;    // f_1..f_modes (exact travelling string)
  std::vector<ModeMatch> modes;      // per mode, its nearest harmonic
  // Index into modes of the smallest |relative_margin|.
  std::size_t closest = 0;
};

struct ModalState {
  bool valid = false;
  std::string reason;
  double speed_m_per_s = 0;
  double rotation_hz = 0;
  RotationSource rotation_source = RotationSource::kNone;
  std::vector<CatenaryModalState> catenaries;
};

struct ModalOptions {
  int mode_count = 3;
  int max_harmonic = 5;
};

// Catenary k carries T_k of the tension estimate; speed and rotation frequency come from the
// rotation tracker (or, without one, |c| = 2 pi R f_rot from the spectrum, which is all the
// frequencies need: they depend on c^2). sheave_harmonics[k-1] is head sheave k's estimate
// (may be shorter than the rope count, or hold invalid estimates: no amplitude then).
ModalState modal_state(const model::HoistParameters& hoist, const TensionEstimate& tension,
                       double speed_m_per_s, double rotation_hz, RotationSource rotation_source,
                       std::span<const HarmonicEstimate> sheave_harmonics,
                       const HarmonicEstimate* drum_harmonics, const ModalOptions& options = {});

}  // namespace catenary::estimate
