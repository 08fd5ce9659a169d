// The hoist as the model sees it: the paper's Table 3 in SI units.
#pragma once

namespace catenary::model {

// Parameters of a multi-rope friction hoist (paper Table 3). SI units throughout.
struct HoistParameters {
  double hoisting_height_m = 0;           // h
  double wheel_radius_m = 0;              // R: head sheaves and drum (same radius)
  double catenary_length_m = 0;           // L: free span drum groove -> head-sheave groove
  double sheave_equivalent_mass_kg = 0;   // m_er: head sheave inertia as a mass at the rope
  double payload_mass_kg = 0;             // m_m: a full load
  double container_mass_kg = 0;           // m_z
  double attached_mass_kg = 0;            // m_q: attached parts incl. tension equilibrator
  int main_rope_count = 0;                // n1
  int tail_rope_count = 0;                // n2
  double main_rope_density_kg_per_m = 0;  // rho
  double tail_rope_density_kg_per_m = 0;  // rho_w
  // Hanging length l of main rope below the head sheave when the conveyance is at its top
  // stop; l grows by the distance travelled as it descends.
  double hanging_length_at_top_m = 0;
  double gravity_m_per_s2 = 9.81;
  bool operator==(const HoistParameters&) const = default;  // a reload compares them (service/window_inputs.h)
};

enum class Load { kEmpty, kFull };

// Direction of the monitored side's conveyance. With the model's sign convention the rope
// speed c is positive while it descends (rope leaves the drum towards the sheave).
enum class TripDirection { kDescending, kAscending };

// A trapezoidal speed profile: accelerate, cruise, decelerate over a distance.
struct TripProfile {
  double distance_m = 0;
  double cruise_speed_m_per_s = 0;
  double acceleration_m_per_s2 = 0;
  double deceleration_m_per_s2 = 0;
  TripDirection direction = TripDirection::kDescending;
  bool operator==(const TripProfile&) const = default;  // a reload compares them (service/window_inputs.h)
};

}  // namespace catenary::model
