// Rope tension along a trip: paper Eqs. (2)-(4). Inline: a trip evaluates them every step.
#pragma once

#include "catenary/model/hoist.h"

namespace catenary::model {

// m_t(t) of paper Eq. (4): the equivalent mass hanging on the catenary side, kg.
//   m_t = m_m + m_z + n2 rho_w (h - l) + m_er + m_q + n1 rho l
// payload_kg is m_m of the present trip (0 for an empty conveyance).
inline double equivalent_mass_kg(const HoistParameters& h, double payload_kg,
                                 double hanging_length_m) {
  return payload_kg + h.container_mass_kg +
         h.tail_rope_count * h.tail_rope_density_kg_per_m * (h.hoisting_height_m - hanging_length_m) +
         h.sheave_equivalent_mass_kg + h.attached_mass_kg +
         h.main_rope_count * h.main_rope_density_kg_per_m * hanging_length_m;
}

// P_A(t) of paper Eq. (3), the mean tension per main rope in the catenary, N:
//   P_A = [m_t (g + a) - m_er g] / n1
// with a the conveyance's upward acceleration. m_er takes part in the acceleration but
// carries no weight, hence the - m_er g.
inline double mean_rope_tension_n(const HoistParameters& h, double payload_kg,
                                  double hanging_length_m, double conveyance_up_accel_m_per_s2) {
  const double m_t = equivalent_mass_kg(h, payload_kg, hanging_length_m);
  return (m_t * (h.gravity_m_per_s2 + conveyance_up_accel_m_per_s2) -
          h.sheave_equivalent_mass_kg * h.gravity_m_per_s2) /
         h.main_rope_count;
}

// Payload of a load state: 0 for empty, the hoist's payload mass for a full load.
double payload_kg(const HoistParameters& hoist, Load load);

// Hanging length l when the conveyance has travelled position_m along the trip (position_m
// = s = integral of c dt, positive downward). A descending trip starts at the top stop, an
// ascending one at the bottom (trip_distance_m below it).
inline double hanging_length_m(const HoistParameters& h, const TripProfile& trip,
                               double position_m) {
  const double start = trip.direction == TripDirection::kDescending
                           ? h.hanging_length_at_top_m
                           : h.hanging_length_at_top_m + trip.distance_m;
  return start + position_m;
}

// The mean tension P_A at cruise (a = 0) with the conveyance `fraction` of the way along the
// trip (0.5: halfway, where the prediction and catenary-sim quote f1), N.
inline double cruise_mean_tension_n(const HoistParameters& h, const TripProfile& trip, double payload_kg,
                                    double fraction = 0.5) {
  const double s = fraction * trip.distance_m * (trip.direction == TripDirection::kDescending ? 1 : -1);
  return mean_rope_tension_n(h, payload_kg, hanging_length_m(h, trip, s), 0.0);
}

}  // namespace catenary::model
