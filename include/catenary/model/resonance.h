// Resonance map: natural frequencies f_n against the excitation harmonics m f_rot.
#pragma once

#include <vector>

namespace catenary::model {

struct ResonancePair {
  int mode = 0;                 // n
  double natural_hz = 0;        // f_n
  int harmonic = 0;             // m
  double excitation_hz = 0;     // m f_rot
  // (f_n - m f_rot) / (m f_rot): negative when the natural frequency sits below the harmonic.
  double relative_margin = 0;
};

struct ResonanceMap {
  double rotation_hz = 0;
  std::vector<ResonancePair> nearest_per_mode;  // for each f_n, the harmonic nearest to it
  std::vector<ResonancePair> pairs;             // every (n, m), ascending |relative_margin|
};

// Rotation frequency of a wheel of radius R at rope speed c: |c| / (2 pi R), Hz.
double rotation_frequency_hz(double speed_m_per_s, double wheel_radius_m);

// Pairs each natural frequency (mode n = index + 1) with harmonics m = 1..max_harmonic.
// A zero rotation frequency yields no pairs.
ResonanceMap resonance_map(const std::vector<double>& natural_hz, double rotation_hz,
                           int max_harmonic = 5);

}  // namespace catenary::model
