// The operating state without the winder's speed stream (a failed encoder gateway must not
// silence the alarms): from the common movement of the cylinder pressures and the rotation
// frequency of the groove spectrum (docs/estimators.md, "Operating state without the speed
// stream").
//
// Every rope of the equilibrator's side carries, on the mean, paper Eq. (3):
//   n1 P_A = m_t (g + a) - m_er g,   m_t = m_t0 + (n1 rho - n2 rho_w) (l - l0)   (Eq. 4)
// with a the conveyance's upward acceleration. At rest and at constant speed a = 0, so the
// mean tension itself gives m_t; during a ramp
//   a = (n1 P_A + m_er g) / m_t - g,   dc/dt = -a   (c > 0 while the conveyance descends),
// so the ramps come out of the tensions with their sign: a trip from rest that starts with the
// tension falling is descending. The speed is the integral of -a through the ramps; at steady
// speed the groove spectrum gives |c| = 2 pi R f_rot, which calibrates it. The model's n1, n2,
// rho, rho_w, m_er and g are the only hoist data used; payload and hanging length need not
// be known (the level at rest or cruise holds them).
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/sample_window.h"
#include "catenary/estimate/trip_detector.h"
#include "catenary/model/hoist.h"

namespace catenary::estimate {

struct FallbackOptions {
  model::HoistParameters hoist;          // n1, n2, rho, rho_w, m_er, g and R
  double smoothing_s = 0.5;              // moving mean of the mean tension
  double accel_enter_m_per_s2 = 0.05;    // |a| beyond this for hold_s: a ramp begins ...
  double accel_leave_m_per_s2 = 0.025;   // ... and below this for hold_s it has ended
  double hold_s = 0.3;
  double level_time_constant_s = 5;      // the level m_t0 follows the tension at rest or cruise
  double stop_fraction = 0.15;           // after a ramp, |c| below this share of the trip's peak: stopped
  double max_ramp_s = 60;                // a "ramp from rest" longer than this is a load change
  double max_accel_m_per_s2 = 1.5;       // a step beyond this at rest is a load change, not a ramp
  double max_speed_m_per_s = 20;         // a "ramp from rest" integrating beyond this: a load
                                         // change (faster than any mine hoist; set the hoist's)
  double spectrum_tolerance = 0.25;      // a spectrum |c| this far from the integrated one is distrusted
  double tension_stale_s = 2;            // no mean tension for this long: unknown
  RateLimits rate = kPressureRates;
  TripDetectorOptions trips;             // for the trips of the fallback's speed
  std::optional<std::string> problem() const;
};

enum class Confidence { kLow, kMedium, kHigh };
const char* to_string(Confidence confidence);  // "low", "medium", "high"

struct FallbackEstimate {
  bool valid = false;                    // false: the state is unknown (reason says why)
  std::string reason;                    // why unknown, or what the state rests on
  double t_s = 0;                        // newest mean tension sample
  OperatingState state = OperatingState::kStopped;
  bool speed_known = false;
  double speed_m_per_s = 0;              // |c|
  std::optional<model::TripDirection> direction;  // from the sign of the departure's step
  double accel_m_per_s2 = 0;             // d|c|/dt (0 outside ramps)
  double conveyance_up_accel_m_per_s2 = 0;  // a of Eq. (3), as the tensions give it
  bool speed_from_spectrum = false;      // |c| calibrated by the spectrum (else integrated)
  Confidence confidence = Confidence::kLow;
};

class FallbackStateEstimator {
 public:
  explicit FallbackStateEstimator(FallbackOptions options);

  // The mean rope tension on the equilibrator's side, N: P_A = mean_k (p_k A_k + offset_k).
  // Refused (counted, with the reason): NaN or <= 0, non-increasing times, off-rate blocks.
  PushResult push_mean_tension(double t0_s, double dt_s, std::span<const double> mean_tension_n);

  // A rotation frequency read off the groove spectrum over [t_s - window_s, t_s]
  // (rotation_from_spectrum), or nullopt when the spectrum showed none. Used only when its
  // whole window lies in one steady or resting stretch of the tensions.
  void push_spectrum_rotation(double t_s, double window_s, std::optional<double> rotation_hz);

  // The state at now_s; unknown when the tension is older than tension_stale_s.
  FallbackEstimate estimate(double now_s) const;
  // Trips of the fallback's speed (source "spectrum"; direction null when unknown).
  std::vector<Trip> take_completed_trips() { return trips_.take_completed(); }
  TripPhase trip_phase(double now_s) const { return trips_.phase(now_s); }

 private:
  enum class Phase { kUnknown, kStopped, kRamp, kSteady };
  void on_smoothed(double t_s, double tension_n);
  void end_ramp(double t_s);
  void start_settling(double t_s, double observed_kg);
  void set_speed_from_spectrum(double speed_m_per_s);

  FallbackOptions options_;
  double kappa_kg_per_m_;                // d m_t / d l = n1 rho - n2 rho_w
  std::optional<double> last_t_s_, prev_t_s_;
  std::deque<std::pair<double, double>> smoothing_;  // (t, P_A) over smoothing_s
  double smoothing_sum_ = 0;
  std::optional<double> level_kg_;       // m_t - kappa l: constant but for the payload
  double travel_m_ = 0;                  // l - l0 = integral of c dt (signed)
  Phase phase_ = Phase::kUnknown;
  double phase_since_s_ = 0;             // start of the present phase (ramp: its start)
  double quiet_since_s_ = 0;             // since when |a| has stayed below accel_leave (any phase)
  std::optional<double> hold_since_s_;   // |a| above accel_enter since
  double hold_dc_ = 0;                   // -integral of a over the hold
  double c_ = 0;                         // signed speed estimate (|c| when !direction_known_)
  bool direction_known_ = false, speed_known_ = false, speed_from_spectrum_ = false;
  double speed_before_ramp_ = 0, ramp_dc_ = 0, trip_peak_ = 0;
  bool ramp_from_rest_ = false;
  bool speeding_up_ = false;             // the ramp's sense: |c| growing
  bool spectrum_confirmed_stop_ = false;  // a spectrum window at rest showed no rotation
  bool settling_ = false;                // after a load change: the level follows the tension
  double settle_ref_kg_ = 0, settle_ref_t_s_ = 0;
  double travel_before_ramp_m_ = 0;
  double a_ = 0, d_speed_dt_ = 0;
  std::optional<double> last_trip_feed_s_;
  std::string note_;                     // what the present state rests on
  TripDetector trips_;
};

}  // namespace catenary::estimate
