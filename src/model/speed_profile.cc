#include "catenary/model/speed_profile.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace catenary::model {

SpeedProfile::SpeedProfile(std::vector<double> t, std::vector<double> c)
    : times_s_(std::move(t)),
      speeds_(std::move(c)),
      positions_(times_s_.size(), 0.0),
      accels_(times_s_.size() - 1, 0.0) {
  assert(times_s_.size() >= 2 && times_s_.size() == speeds_.size());
  for (size_t i = 1; i < times_s_.size(); ++i) {
    positions_[i] = positions_[i - 1] +
                    0.5 * (speeds_[i - 1] + speeds_[i]) * (times_s_[i] - times_s_[i - 1]);
    accels_[i - 1] = (speeds_[i] - speeds_[i - 1]) / (times_s_[i] - times_s_[i - 1]);
  }
}

double top_speed_m_per_s(const TripProfile& trip) {
  const double a1 = trip.acceleration_m_per_s2, a2 = trip.deceleration_m_per_s2;
  const double v = trip.cruise_speed_m_per_s;
  if (v * v / (2 * a1) + v * v / (2 * a2) > trip.distance_m) return std::sqrt(2 * trip.distance_m * a1 * a2 / (a1 + a2));
  return v;
}

SpeedProfile SpeedProfile::trapezoidal(const TripProfile& trip) {
  const double sign = trip.direction == TripDirection::kDescending ? 1.0 : -1.0;
  const double a1 = trip.acceleration_m_per_s2;
  const double a2 = trip.deceleration_m_per_s2;
  double v = trip.cruise_speed_m_per_s;
  // Distance spent accelerating and decelerating: v^2/(2 a1) + v^2/(2 a2).
  const double ramp_distance = v * v / (2 * a1) + v * v / (2 * a2);
  if (ramp_distance > trip.distance_m) {
    v = std::sqrt(2 * trip.distance_m * a1 * a2 / (a1 + a2));  // triangular profile
  }
  const double t1 = v / a1;
  const double cruise_s = (trip.distance_m - v * v / (2 * a1) - v * v / (2 * a2)) / v;
  const double t2 = t1 + std::max(0.0, cruise_s);
  const double t3 = t2 + v / a2;
  if (t2 > t1) return SpeedProfile({0.0, t1, t2, t3}, {0.0, sign * v, sign * v, 0.0});
  return SpeedProfile({0.0, t1, t3}, {0.0, sign * v, 0.0});
}

std::optional<SpeedProfile> SpeedProfile::from_samples(const std::vector<double>& t,
                                                       const std::vector<double>& c,
                                                       std::string* error) {
  auto fail = [&](std::string what) {
    if (error) *error = std::move(what);
    return std::nullopt;
  };
  if (t.size() != c.size()) return fail("speed series: times and speeds differ in length");
  if (t.size() < 2) return fail("speed series: at least two samples are needed");
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(c[i])) {
      return fail("speed series: sample " + std::to_string(i) + " is not a finite number");
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      return fail("speed series: times must increase strictly (sample " + std::to_string(i) + ")");
    }
  }
  return SpeedProfile(t, c);
}

SpeedProfile SpeedProfile::constant(double speed, double duration) {
  return SpeedProfile({0.0, duration}, {speed, speed});
}

KinematicState SpeedProfile::at(double t) const {
  if (t <= times_s_.front()) {
    return {speeds_.front() * (t - times_s_.front()), speeds_.front(), 0.0};
  }
  if (t >= times_s_.back()) {
    return {positions_.back() + speeds_.back() * (t - times_s_.back()), speeds_.back(), 0.0};
  }
  const auto it = std::upper_bound(times_s_.begin(), times_s_.end(), t);
  const size_t i = static_cast<size_t>(it - times_s_.begin()) - 1;
  const double dt = t - times_s_[i];
  const double accel = accels_[i];
  return {positions_[i] + speeds_[i] * dt + 0.5 * accel * dt * dt, speeds_[i] + accel * dt,
          accel};
}

double SpeedProfile::max_abs_speed_m_per_s() const {
  double m = 0;
  for (double c : speeds_) m = std::max(m, std::abs(c));
  return m;
}

std::optional<TimeInterval> SpeedProfile::longest_steady_interval(double tol) const {
  const double floor_speed = 0.5 * max_abs_speed_m_per_s();
  std::optional<TimeInterval> best;
  std::optional<TimeInterval> run;
  for (size_t i = 0; i + 1 < times_s_.size(); ++i) {
    const double accel = (speeds_[i + 1] - speeds_[i]) / (times_s_[i + 1] - times_s_[i]);
    const bool steady = std::abs(accel) <= tol && std::abs(speeds_[i]) >= floor_speed &&
                        floor_speed > 0;
    if (steady) {
      if (!run) run = TimeInterval{times_s_[i], times_s_[i + 1]};
      else run->end_s = times_s_[i + 1];
    } else {
      run.reset();
    }
    if (run && (!best || run->duration_s() > best->duration_s())) best = run;
  }
  return best;
}

}  // namespace catenary::model
