// An invented second hoist, unlike the paper's in every dimension the model sees: six main
// ropes on a 62 m span, 1.6 m wheels, 12 m/s, 900 m of shaft, and tail ropes lighter than the
// main ropes (n1 rho - n2 rho_w = 2.6 kg/m), so that the tension drifts by ~4 % over a trip
// where the paper's drifts by 0.1 %. At b = 1, empty, f1 = 1.15 Hz against a rotation of
// 1.19 Hz: its first harmonic, not the second, is the dangerous one.
#pragma once

#include "catenary/model/excitation.h"
#include "catenary/model/hoist.h"

namespace catenary::testing {

inline model::HoistParameters second_hoist() {
  model::HoistParameters h;
  h.hoisting_height_m = 900;
  h.wheel_radius_m = 1.6;
  h.catenary_length_m = 62;
  h.sheave_equivalent_mass_kg = 5000;
  h.payload_mass_kg = 25000;
  h.container_mass_kg = 30000;
  h.attached_mass_kg = 8000;
  h.main_rope_count = 6;
  h.tail_rope_count = 4;
  h.main_rope_density_kg_per_m = 5.1;
  h.tail_rope_density_kg_per_m = 7.0;
  h.hanging_length_at_top_m = 0;
  return h;
}

inline model::TripProfile second_trip() {
  return {900, 12.0, 0.9, 1.0, model::TripDirection::kDescending};
}

// Its sheave wobbles at the 1st and 3rd harmonics, its drum at the 1st.
inline model::GrooveExcitation second_sheave() { return model::GrooveExcitation({{1, 2.0e-3, 0.4}, {3, 0.8e-3, -1.0}}); }
inline model::GrooveExcitation second_drum() { return model::GrooveExcitation({{1, 0.3e-3, 0.0}}); }

}  // namespace catenary::testing
