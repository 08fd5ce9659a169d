// Trip kinematics: rope speed c(t) piecewise linear in time, position s(t) = integral of c.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "catenary/model/hoist.h"

namespace catenary::model {

struct KinematicState {
  double position_m = 0;          // s(t) = integral of c dt from the trip's start
  double speed_m_per_s = 0;       // c(t), + while the monitored side's conveyance descends
  double accel_m_per_s2 = 0;      // dc/dt
};

struct TimeInterval {
  double start_s = 0;
  double end_s = 0;
  double duration_s() const { return end_s - start_s; }
};

// The highest speed of a trapezoidal trip: its cruise speed, or the top of a triangle when
// the distance is too short to reach it (|c|, m/s).
double top_speed_m_per_s(const TripProfile& trip);

// c(t) through knots (t_i, c_i), linear between them, so that dc/dt is constant on each
// segment and s(t) is integrated exactly. Before the first knot and after the last the speed
// holds the end value.
class SpeedProfile {
 public:
  // The trapezoidal trip of a hoist: rest, accelerate, cruise, decelerate, rest. A trip too
  // short to reach cruise speed becomes triangular. Requires positive distance, speed and
  // accelerations (validated where the profile is read).
  static SpeedProfile trapezoidal(const TripProfile& trip);

  // A measured speed series. Returns nullopt and sets *error when times are not strictly
  // increasing, fewer than two samples are given or a value is not finite.
  static std::optional<SpeedProfile> from_samples(const std::vector<double>& times_s,
                                                  const std::vector<double>& speeds_m_per_s,
                                                  std::string* error);

  // A constant speed for duration_s (c = speed from t = 0).
  static SpeedProfile constant(double speed_m_per_s, double duration_s);

  KinematicState at(double t_s) const;
  // The same, for times visited in increasing order: *segment remembers where the last call
  // ended, so a trip's steps cost no search (start it at 0). Inline: called every step.
  KinematicState at(double t_s, size_t* segment) const {
    size_t& i = *segment;
    if (i + 1 >= times_s_.size() || t_s < times_s_[i]) return at(t_s);
    while (i + 2 < times_s_.size() && t_s >= times_s_[i + 1]) ++i;
    if (t_s >= times_s_[i + 1]) return at(t_s);  // past the last knot
    const double dt = t_s - times_s_[i];
    const double accel = accels_[i];
    return {positions_[i] + speeds_[i] * dt + 0.5 * accel * dt * dt, speeds_[i] + accel * dt,
            accel};
  }
  double start_s() const { return times_s_.front(); }
  double end_s() const { return times_s_.back(); }
  double duration_s() const { return end_s() - start_s(); }
  double max_abs_speed_m_per_s() const;
  // The knots (t_i, c_i): c' is constant between neighbours.
  const std::vector<double>& knot_times_s() const { return times_s_; }
  const std::vector<double>& knot_speeds_m_per_s() const { return speeds_; }

  // The longest interval of constant speed (|dc/dt| <= accel_tolerance) at a speed of at
  // least half the maximum: the "constant-speed part" of a trip. nullopt if none.
  std::optional<TimeInterval> longest_steady_interval(double accel_tolerance_m_per_s2 = 1e-9) const;

 private:
  SpeedProfile(std::vector<double> t, std::vector<double> c);
  std::vector<double> times_s_;
  std::vector<double> speeds_;
  std::vector<double> positions_;  // s at each knot
  std::vector<double> accels_;     // dc/dt on each segment (one fewer than the knots)
};

}  // namespace catenary::model
