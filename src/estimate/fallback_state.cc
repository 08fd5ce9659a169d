#include "catenary/estimate/fallback_state.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace catenary::estimate {

namespace {

// The trip detector behind the fallback sees a speed sampled at most this often.
constexpr double kTripFeedIntervalS = 0.05;

std::string fixed(double v, const char* unit) {
  char text[48];
  std::snprintf(text, sizeof text, "%.2f %s", v, unit);
  return text;
}

}  // namespace

const char* to_string(Confidence c) {
  switch (c) {
    case Confidence::kLow: return "low";
    case Confidence::kMedium: return "medium";
    case Confidence::kHigh: return "high";
  }
  return "?";
}

std::optional<std::string> FallbackOptions::problem() const {
  const auto& h = hoist;
  if (h.main_rope_count < 1) return "hoist: main_rope_count must be >= 1";
  if (!(h.wheel_radius_m > 0)) return "hoist: wheel_radius_m must be > 0";
  if (!(h.gravity_m_per_s2 > 0)) return "hoist: gravity_m_per_s2 must be > 0";
  if (!(h.sheave_equivalent_mass_kg >= 0)) return "hoist: sheave_equivalent_mass_kg must be >= 0";
  if (!(smoothing_s > 0)) return "smoothing_s must be > 0";
  if (!(accel_leave_m_per_s2 > 0 && accel_enter_m_per_s2 >= accel_leave_m_per_s2))
    return "need 0 < accel_leave_m_per_s2 <= accel_enter_m_per_s2";
  if (!(hold_s >= 0)) return "hold_s must be >= 0";
  if (!(level_time_constant_s > 0)) return "level_time_constant_s must be > 0";
  if (!(stop_fraction > 0 && stop_fraction < 1)) return "stop_fraction must be in (0, 1)";
  if (!(max_ramp_s > hold_s)) return "max_ramp_s must exceed hold_s";
  if (!(max_accel_m_per_s2 > accel_enter_m_per_s2)) return "max_accel_m_per_s2 must exceed accel_enter_m_per_s2";
  if (!(max_speed_m_per_s > 0)) return "max_speed_m_per_s must be > 0";
  if (!(spectrum_tolerance > 0)) return "spectrum_tolerance must be > 0";
  if (!(tension_stale_s > 0)) return "tension_stale_s must be > 0";
  if (auto bad = rate.problem()) return "rate: " + *bad;
  if (auto bad = trips.problem()) return "trips: " + *bad;
  return std::nullopt;
}

FallbackStateEstimator::FallbackStateEstimator(FallbackOptions options)
    : options_(options),
      kappa_kg_per_m_(options.hoist.main_rope_count * options.hoist.main_rope_density_kg_per_m -
                      options.hoist.tail_rope_count * options.hoist.tail_rope_density_kg_per_m),
      trips_(options.trips) {
  note_ = "no mean tension yet";
}

PushResult FallbackStateEstimator::push_mean_tension(double t0, double dt, std::span<const double> p) {
  PushResult r = push_block(t0, dt, p, last_t_s_, [this](double t, double v) {
    if (!(v > 0)) return;  // counted below
    smoothing_.push_back({t, v});
    smoothing_sum_ += v;
    while (smoothing_.front().first <= t - options_.smoothing_s) {
      smoothing_sum_ -= smoothing_.front().second;
      smoothing_.pop_front();
    }
    if (smoothing_.size() == 1) smoothing_sum_ = v;  // re-anchored: no rounding carried over
    last_t_s_ = t;
    on_smoothed(t, smoothing_sum_ / double(smoothing_.size()));
  }, &options_.rate);
  for (double v : p) {  // a tension must be positive: the estimator above skipped these
    if (std::isfinite(v) && !(v > 0)) {
      ++r.refused, --r.accepted;
      if (r.reason.empty()) r.reason = "mean tension must be > 0 N";
    }
  }
  return r;
}

void FallbackStateEstimator::on_smoothed(double t, double tension_n) {
  const auto& h = options_.hoist;
  const double g = h.gravity_m_per_s2;
  const double dt = prev_t_s_ ? t - *prev_t_s_ : 0.0;
  prev_t_s_ = t;
  // Eq. (3): n1 P_A + m_er g = m_t (g + a).
  const double force_n = h.main_rope_count * tension_n + h.sheave_equivalent_mass_kg * g;
  const double observed_kg = force_n / g;  // m_t if a = 0
  if (!level_kg_) {
    level_kg_ = observed_kg - kappa_kg_per_m_ * travel_m_;
    quiet_since_s_ = t;
  }
  const double m_t = *level_kg_ + kappa_kg_per_m_ * travel_m_;
  a_ = force_n / m_t - g;
  const double abs_a = std::abs(a_);
  if (abs_a >= options_.accel_leave_m_per_s2) quiet_since_s_ = t;
  if (abs_a > options_.accel_enter_m_per_s2) {
    if (!hold_since_s_) hold_since_s_ = t - dt, hold_dc_ = 0;
    hold_dc_ += -a_ * dt;
  } else {
    hold_since_s_.reset();
    hold_dc_ = 0;
  }
  const bool quiet = t - quiet_since_s_ >= options_.hold_s;
  d_speed_dt_ = 0;

  if (settling_) {
    // After a load change the level follows the tension until it has held still for 1 s
    // (within what accel_leave_m_per_s2 would move it): no ramp is looked for meanwhile.
    level_kg_ = observed_kg - kappa_kg_per_m_ * travel_m_;
    a_ = 0, hold_since_s_.reset(), hold_dc_ = 0, quiet_since_s_ = t;
    if (t - settle_ref_t_s_ >= 1.0) {
      if (std::abs(observed_kg - settle_ref_kg_) < observed_kg * options_.accel_leave_m_per_s2 / g) {
        settling_ = false;
        note_ = "stopped; the tensions settled after a load change";
      }
      settle_ref_kg_ = observed_kg, settle_ref_t_s_ = t;
    }
  } else if (phase_ != Phase::kRamp) {
    if (hold_since_s_ && t - *hold_since_s_ >= options_.hold_s) {
      // A ramp began at hold_since_s_.
      if (phase_ == Phase::kStopped && abs_a > options_.max_accel_m_per_s2) {
        // Far beyond any winder's ramp: mass was loaded or unloaded at rest.
        start_settling(t, observed_kg);
        note_ = "a step of the tensions at rest beyond max_accel_m_per_s2: a load change";
      } else {
        ramp_from_rest_ = phase_ == Phase::kStopped;
        travel_before_ramp_m_ = travel_m_;
        spectrum_confirmed_stop_ = false;
        speed_before_ramp_ = speed_known_ ? std::abs(c_) : 0.0;
        if (ramp_from_rest_) {
          c_ = hold_dc_, direction_known_ = true, speed_known_ = true, trip_peak_ = 0;
          speed_from_spectrum_ = false;
        } else if (phase_ == Phase::kSteady && direction_known_) {
          c_ += hold_dc_;
        } else if (phase_ == Phase::kUnknown) {
          speed_known_ = false;
        }
        ramp_dc_ = hold_dc_;
        speeding_up_ = ramp_from_rest_ || (direction_known_ && (c_ >= 0 ? -a_ : a_) > 0);
        phase_ = Phase::kRamp;
        phase_since_s_ = *hold_since_s_;
        note_ = ramp_from_rest_ ? "a departure: the tensions moved together" : "a ramp in the tensions";
      }
    } else if (abs_a < options_.accel_leave_m_per_s2) {
      // At rest or at constant speed a = 0: the tension gives the level of m_t.
      const double alpha = 1 - std::exp(-dt / options_.level_time_constant_s);
      *level_kg_ += alpha * ((observed_kg - kappa_kg_per_m_ * travel_m_) - *level_kg_);
    }
    if (phase_ == Phase::kSteady && direction_known_) travel_m_ += c_ * dt;
    if (phase_ == Phase::kStopped) c_ = 0;
  } else {
    // In a ramp: dc/dt = -a (the conveyance's upward acceleration slows a descent).
    ramp_dc_ += -a_ * dt;
    if (direction_known_) {
      c_ += -a_ * dt;
      travel_m_ += c_ * dt;
      d_speed_dt_ = (c_ >= 0 ? -a_ : a_);
      // The sense changes only on a clear acceleration, not on the noise about a = 0 as
      // the ramp ends (nor as a triangular trip turns from speeding up to slowing down).
      if (abs_a > options_.accel_enter_m_per_s2) speeding_up_ = d_speed_dt_ > 0;
      trip_peak_ = std::max(trip_peak_, std::abs(c_));
    }
    const bool load_change = ramp_from_rest_ && (t - phase_since_s_ > options_.max_ramp_s ||
                                                 abs_a > options_.max_accel_m_per_s2 ||
                                                 std::abs(c_) > options_.max_speed_m_per_s);
    if (load_change) {
      // The "departure" was mass loaded or unloaded at rest: back to rest, the travel of the
      // false ramp undone, and the level follows the tension until it settles.
      phase_ = Phase::kStopped, phase_since_s_ = t, c_ = 0;
      travel_m_ = travel_before_ramp_m_;
      start_settling(t, observed_kg);
      note_ = "a tension change at rest that did not end like a ramp: a load change";
      trips_.discard_current();
    } else if (quiet) {
      end_ramp(quiet_since_s_);
    }
  }
  // The trips of the fallback's speed, whenever it is known.
  if (phase_ != Phase::kUnknown && speed_known_ &&
      (!last_trip_feed_s_ || t - *last_trip_feed_s_ >= kTripFeedIntervalS)) {
    trips_.push_estimated_speed(t, direction_known_ ? c_ : std::abs(c_), direction_known_);
    last_trip_feed_s_ = t;
  }
}

void FallbackStateEstimator::start_settling(double t, double observed_kg) {
  settling_ = true;
  settle_ref_kg_ = observed_kg, settle_ref_t_s_ = t;
  level_kg_ = observed_kg - kappa_kg_per_m_ * travel_m_;
  hold_since_s_.reset();
  hold_dc_ = 0;
}

void FallbackStateEstimator::end_ramp(double t_end) {
  phase_since_s_ = t_end;
  const double stop_below = options_.stop_fraction * std::max(trip_peak_, speed_before_ramp_);
  if (direction_known_ && speed_known_) {
    if (std::abs(c_) < stop_below || std::abs(c_) < options_.trips.stopped_below_m_per_s) {
      phase_ = Phase::kStopped, c_ = 0;
      note_ = "stopped: the deceleration brought the integrated speed to rest";
    } else {
      phase_ = Phase::kSteady;
      note_ = "steady after a ramp; the speed integrated from the tensions";
    }
    speed_from_spectrum_ = false;
    return;
  }
  if (speed_known_) {
    // Direction unknown (the speed came from the spectrum alone): a deceleration that ends
    // at rest, or an acceleration when a deceleration would have reversed the travel.
    const double v = std::abs(c_), change = std::abs(ramp_dc_);
    if (std::abs(v - change) < options_.stop_fraction * v) {
      phase_ = Phase::kStopped, c_ = 0;
      note_ = "stopped: the ramp took away the speed the spectrum showed";
      return;
    }
    if (change > v * (1 + options_.stop_fraction)) {
      // It accelerated: c grew in the sense of the ramp's change.
      direction_known_ = true;
      c_ = (ramp_dc_ > 0 ? 1.0 : -1.0) * (v + change);
      phase_ = Phase::kSteady;
      speed_from_spectrum_ = false;
      note_ = "steady after an acceleration; the speed integrated from the tensions";
      return;
    }
    speed_known_ = false;
  }
  phase_ = Phase::kUnknown;
  note_ = "a ramp from an unknown state: the speed is unknown until the spectrum shows it";
}

void FallbackStateEstimator::set_speed_from_spectrum(double speed) {
  c_ = direction_known_ ? (c_ >= 0 ? speed : -speed) : speed;
  speed_known_ = true, speed_from_spectrum_ = true;
}

void FallbackStateEstimator::push_spectrum_rotation(double t, double window_s, std::optional<double> f_hz) {
  // The window must lie in one quiet stretch that the tensions cover.
  if (!last_t_s_ || phase_ == Phase::kRamp || t - window_s < phase_since_s_ || t > *last_t_s_ + 1.0) return;
  if (hold_since_s_ && *hold_since_s_ < t) return;
  if (f_hz && !(std::isfinite(*f_hz) && *f_hz > 0)) f_hz.reset();
  const double speed = f_hz ? 2 * std::numbers::pi * options_.hoist.wheel_radius_m * *f_hz : 0.0;
  switch (phase_) {
    case Phase::kSteady:
      if (!f_hz) return;  // a groove without harmonics shows nothing at any speed
      if (speed_known_ && !speed_from_spectrum_ &&
          std::abs(speed - std::abs(c_)) > options_.spectrum_tolerance * std::abs(c_) + 0.1) {
        note_ = "steady; the spectrum's " + fixed(speed, "m/s") + " disagrees with the integrated " +
                fixed(std::abs(c_), "m/s") + " and is not used";
        return;
      }
      set_speed_from_spectrum(speed);
      note_ = "steady; the speed from the groove spectrum";
      return;
    case Phase::kStopped:
      if (!f_hz) {
        spectrum_confirmed_stop_ = true;
        return;
      }
      [[fallthrough]];
    case Phase::kUnknown:
      if (f_hz) {
        // Turning at constant speed through the whole window: a departure was not seen.
        phase_ = Phase::kSteady, phase_since_s_ = t - window_s;
        direction_known_ = false;
        set_speed_from_spectrum(speed);
        note_ = "steady: the groove spectrum shows rotation and the tensions no ramp (direction unknown)";
      } else {
        phase_ = Phase::kStopped, phase_since_s_ = t - window_s;
        c_ = 0, speed_known_ = true, direction_known_ = false, speed_from_spectrum_ = false;
        spectrum_confirmed_stop_ = false;
        note_ = "stopped: no rotation in the groove spectrum and no ramp in the tensions";
      }
      return;
    case Phase::kRamp: return;
  }
}

FallbackEstimate FallbackStateEstimator::estimate(double now_s) const {
  FallbackEstimate e;
  e.t_s = last_t_s_.value_or(0);
  if (!last_t_s_) {
    e.reason = "no mean tension yet";
    return e;
  }
  if (now_s - *last_t_s_ > options_.tension_stale_s) {
    e.reason = "no mean tension for " + fixed(now_s - *last_t_s_, "s");
    return e;
  }
  e.reason = note_;
  e.conveyance_up_accel_m_per_s2 = a_;
  e.speed_known = speed_known_;
  e.speed_m_per_s = speed_known_ ? std::abs(c_) : 0.0;
  e.speed_from_spectrum = speed_from_spectrum_;
  if (direction_known_ && c_ != 0) e.direction = c_ > 0 ? model::TripDirection::kDescending : model::TripDirection::kAscending;
  switch (phase_) {
    case Phase::kUnknown: return e;
    case Phase::kStopped:
      e.valid = true;
      e.state = OperatingState::kStopped;
      e.speed_m_per_s = 0, e.speed_known = true;
      e.confidence = spectrum_confirmed_stop_ ? Confidence::kHigh
                     : note_.rfind("stopped: no rotation", 0) == 0 ? Confidence::kLow : Confidence::kMedium;
      return e;
    case Phase::kSteady:
      e.valid = true;
      e.state = OperatingState::kSteady;
      e.confidence = speed_from_spectrum_ && direction_known_ ? Confidence::kHigh
                     : speed_known_ ? Confidence::kMedium : Confidence::kLow;
      return e;
    case Phase::kRamp:
      if (!direction_known_) {
        e.reason = "a ramp while the direction of travel is unknown: accelerating or decelerating";
        return e;
      }
      e.valid = true;
      e.accel_m_per_s2 = d_speed_dt_;
      e.state = speeding_up_ ? OperatingState::kAccelerating : OperatingState::kDecelerating;
      e.confidence = Confidence::kMedium;
      return e;
  }
  return e;
}

}  // namespace catenary::estimate
