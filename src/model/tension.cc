#include "catenary/model/tension.h"

namespace catenary::model {

double equivalent_mass_kg(const HoistParameters& h, double payload, double hanging) {
  return payload + h.container_mass_kg +
         h.tail_rope_count * h.tail_rope_density_kg_per_m * (h.hoisting_height_m - hanging) +
         h.sheave_equivalent_mass_kg + h.attached_mass_kg +
         h.main_rope_count * h.main_rope_density_kg_per_m * hanging;
}

double mean_rope_tension_n(const HoistParameters& h, double payload, double hanging,
                           double up_accel) {
  const double m_t = equivalent_mass_kg(h, payload, hanging);
  return (m_t * (h.gravity_m_per_s2 + up_accel) -
          h.sheave_equivalent_mass_kg * h.gravity_m_per_s2) /
         h.main_rope_count;
}

double payload_kg(const HoistParameters& h, Load load) {
  return load == Load::kFull ? h.payload_mass_kg : 0.0;
}

double hanging_length_m(const HoistParameters& h, const TripProfile& trip, double s) {
  const double start = trip.direction == TripDirection::kDescending
                           ? h.hanging_length_at_top_m
                           : h.hanging_length_at_top_m + trip.distance_m;
  return start + s;
}

}  // namespace catenary::model
