// The wheels' rotation angle theta(t) = s(t)/R from the winder's speed or position stream,
// the rotation frequency and the operating state (docs/model.md, "Boundary excitation").
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>

#include "catenary/estimate/sample_window.h"
#include "catenary/option_problems.h"

namespace catenary::estimate {

enum class OperatingState { kStopped, kAccelerating, kSteady, kDecelerating };
const char* to_string(OperatingState state);

// Where an angle or rotation frequency came from. kSpectrum: no speed or position stream,
// the rotation frequency was read off the deflection spectrum (constant speed assumed).
enum class RotationSource { kNone, kSpeed, kPosition, kSpectrum };
const char* to_string(RotationSource source);

struct RotationTrackerOptions {
  double wheel_radius_m = 0;                 // R: head sheaves and drum
  double history_s = 120;                    // how far back angles can be asked for
  double max_gap_s = 1.0;                    // a longer gap between samples breaks the angle
  double stopped_below_m_per_s = 0.05;       // |c| below this: stopped ...
  double moving_above_m_per_s = 0.08;        // ... until |c| rises above this (hysteresis)
  double accel_enter_m_per_s2 = 0.10;        // d|c|/dt beyond this: accelerating/decelerating
  double accel_leave_m_per_s2 = 0.05;        // ... until it falls back below this
  double accel_window_s = 1.0;               // dc/dt is the LS slope of c over this window
  RateLimits rate = kWinderRates;            // speed and position blocks outside are refused
  std::size_t max_knots = 0;                 // bound of the history in samples; 0: derived,
                                             // rate.max_samples(history_s) + 1
  // Every problem, each naming its field (empty when usable).
  OptionProblems problems() const;
  bool operator==(const RotationTrackerOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

struct RotationState {
  bool valid = false;
  std::string reason;                        // why not valid
  RotationSource source = RotationSource::kNone;
  double t_s = 0;                            // time of the newest sample
  double speed_m_per_s = 0;                  // c, + while the monitored conveyance descends
  double accel_m_per_s2 = 0;                 // dc/dt, smoothed over accel_window_s
  double rotation_hz = 0;                    // |c| / (2 pi R)
  double angle_rad = 0;                      // theta at t_s (origin: first sample of the run)
  OperatingState state = OperatingState::kStopped;
};

// Integrates the speed stream (trapezoid, so theta is exact for piecewise-linear c) or, when
// no speed stream has been seen, follows the position stream (depth below the top stop, m).
// Speed wins: once speed samples arrive, position samples are only counted.
class RotationTracker {
 public:
  explicit RotationTracker(RotationTrackerOptions options);

  // Refused (counted, with the reason): NaN, non-increasing times, rates outside
  // options.rate. The history keeps history_s and at most max_knots samples.
  PushResult push_speed(double t0_s, double dt_s, std::span<const double> speed_m_per_s);
  PushResult push_position(double t0_s, double dt_s, std::span<const double> position_m);

  // theta(t) in rad, for t within the continuous history (no gap longer than max_gap_s
  // between t and the newest sample); nullopt outside it, so a caller waits or drops.
  std::optional<double> angle_rad(double t_s) const;
  // theta at each of the ascending times t_s (NaN where unknown), in one merged pass.
  void angles_rad(std::span<const double> t_s, std::span<double> angle_rad) const;

  // Start of the present continuous stretch of angle (after the last gap), s. It does not
  // move while the stretch lasts, even once its oldest angles leave the history.
  std::optional<double> continuous_since_s() const;
  RotationState state() const { return state_; }
  const RotationTrackerOptions& options() const { return options_; }

 private:
  struct Knot {
    double t_s, position_m, speed_m_per_s;
  };
  void add_knot(double t_s, double position_m, double speed_m_per_s, bool gap_before);
  double position_between(const Knot& a, const Knot& b, double t_s) const;
  void update_state();
  void slide_window();

  RotationTrackerOptions options_;
  std::size_t max_knots_;
  RotationSource source_ = RotationSource::kNone;
  std::deque<Knot> knots_;          // only the continuous stretch since the last gap
  double stretch_start_s_ = 0;      // time of the stretch's first knot
  // Least-squares sums over the knots of the last accel_window_s (the newest window_count_).
  struct SlopeSums {
    double n = 0, x = 0, xx = 0, c = 0, xc = 0, s = 0, xs = 0;
  };
  SlopeSums window_;
  std::size_t window_count_ = 0, since_resum_ = 0;
  bool resum_ = true;
  double origin_t_s_ = 0, origin_position_m_ = 0;
  std::optional<double> last_speed_t_s_, last_position_t_s_;
  RotationState state_;
};

}  // namespace catenary::estimate
