// Trips of the winder from its speed stream (or, without one, its position stream): start
// and end, direction, cruise speed and the ramps' acceleration and deceleration, cruise
// start and end, distance, and the live phase (docs/estimators.md, "Trips"). A trip begins
// when |c| rises above moving_above_m_per_s and ends when the winder stops (|c| below
// stopped_below_m_per_s for stop_hold_s). Nothing here knows one hoist: the cruise is the
// plateau the trip itself reaches, the ramps are fitted between fractions of it, and the
// absolute thresholds are sensor-noise levels (configurable).
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "catenary/estimate/sample_window.h"
#include "catenary/model/hoist.h"

namespace catenary::estimate {

enum class TripPhase { kUnknown, kStopped, kAccelerating, kCruising, kDecelerating };
const char* to_string(TripPhase phase);  // "unknown", "stopped", "accelerating", ...

// What a trip was detected from: the speed stream, the position stream (speed by
// differences), or the fallback of the groove spectrum and the cylinder pressures.
enum class TripSource { kSpeed, kPosition, kSpectrum };
const char* to_string(TripSource source);  // "speed", "position", "spectrum"

// One completed trip: everything the pipeline publishes on event/trip. Times are event
// times (epoch s); speeds are magnitudes, m/s; accelerations magnitudes, m/s^2.
struct Trip {
  double start_t_s = 0;          // last sample at rest before the motion (or the first moving one)
  double end_t_s = 0;            // first sample at rest that lasted stop_hold_s (or the last one)
  std::optional<double> cruise_start_t_s, cruise_end_t_s;  // nullopt: no cruise was reached
  std::optional<model::TripDirection> direction;  // descending ("down": c > 0); nullopt: unknown
  double cruise_speed_m_per_s = 0;  // median |c| over the cruise; the peak when none was reached
  double peak_speed_m_per_s = 0;    // the largest |c| (0.1 s means)
  std::optional<double> accel_m_per_s2, decel_m_per_s2;  // nullopt: that ramp was not seen
  double distance_m = 0;         // |position difference| or the integral of |c| dt
  bool distance_from_position = false;
  TripSource source = TripSource::kSpeed;
  std::optional<std::string> degraded;  // why the record is less than a clean trip, if it is
  bool reached_cruise() const { return cruise_start_t_s.has_value(); }
};

// "down", "up" or nullptr (unknown), as event/trip spells the direction.
const char* direction_name(const std::optional<model::TripDirection>& direction);

struct TripDetectorOptions {
  double stopped_below_m_per_s = 0.05;  // |c| below this: at rest ...
  double moving_above_m_per_s = 0.10;   // ... until it rises above this (hysteresis)
  double stop_hold_s = 1.0;             // at rest this long ends a trip
  double bin_s = 0.1;                   // a trip's samples are kept as means over bins of this
  std::size_t max_bins = 36000;         // at most this many (1 h at 0.1 s); a longer trip's
                                        // bins are merged pairwise (resolution halves)
  double cruise_band = 0.03;            // cruising: within this share of the cruise speed ...
  double noise_floor_m_per_s = 0.02;    // ... plus this
  double min_cruise_s = 2.0;            // a plateau shorter than this is no cruise
  double ramp_low = 0.2, ramp_high = 0.8;  // ramps fitted between these fractions of the cruise
  double phase_window_s = 1.0;          // live phase: d|c|/dt is the LS slope over this
  double accel_enter_m_per_s2 = 0.05;   // |d|c|/dt| beyond this: accelerating / decelerating ...
  double accel_leave_m_per_s2 = 0.025;  // ... until it falls below this
  double max_gap_s = 1.0;               // a longer silence inside a trip is a gap: bridged
                                        // linearly and reported (degraded) ...
  double max_bridge_s = 10.0;           // ... up to this; a longer one cuts the trip
  double position_diff_s = 0.2;         // position stream: speed = ds/dt over this
  double stale_after_s = 3.0;           // phase(now) is unknown when the newest sample is older
  RateLimits rate = kWinderRates;
  std::size_t max_completed = 16;       // completed trips kept until taken
  std::optional<std::string> problem() const;
};

// The live state of a trip in progress.
struct TripInProgress {
  double start_t_s = 0;
  std::optional<model::TripDirection> direction;
  double peak_speed_m_per_s = 0;
  double distance_m = 0;                // integral of |c| so far
  TripSource source = TripSource::kSpeed;
};

class TripDetector {
 public:
  explicit TripDetector(TripDetectorOptions options = {});

  // The winder's speed, m/s, signed (+ while the monitored side's conveyance descends).
  PushResult push_speed(double t0_s, double dt_s, std::span<const double> speed_m_per_s);
  // The conveyance's depth below its top stop, m. Used for detection only while no speed
  // sample has come for max_gap_s (speed then by differences over position_diff_s); always
  // for the distance of a trip whose start and end it covers.
  PushResult push_position(double t0_s, double dt_s, std::span<const double> position_m);
  // A speed estimated elsewhere (the fallback of groove spectrum and pressures): |c| when
  // the direction is not known (signed = false), else signed c.
  PushResult push_estimated_speed(double t_s, double speed_m_per_s, bool is_signed);

  // The phase at now_s: kUnknown before any sample or once the newest is older than
  // stale_after_s.
  TripPhase phase(double now_s) const;
  std::optional<TripInProgress> current() const;
  // Drops the trip in progress: its caller found it was none (the fallback's load change).
  void discard_current();
  // Completed trips since the last call, oldest first (at most max_completed are kept).
  std::vector<Trip> take_completed();
  const TripDetectorOptions& options() const { return options_; }

 private:
  struct Bin {
    double t_sum = 0, speed_sum = 0;  // of t and |c|
    std::size_t n = 0;
    double t() const { return t_sum / double(n); }
    double speed() const { return speed_sum / double(n); }
  };
  struct Open {  // the trip in progress
    double start_t_s = 0;
    TripSource source = TripSource::kSpeed;
    bool direction_known = true;
    double bin_s = 0;
    std::vector<Bin> bins;
    double peak_speed = 0, distance_m = 0, signed_distance_m = 0;
    double longest_gap_s = 0;
    bool mixed = false;                  // samples from another source joined it
    std::vector<std::string> notes;
    std::optional<double> start_position_m;
    bool start_position_pending = false;  // the position stream had not reached the start yet
    std::optional<double> rest_since_s;  // first sample of the present stretch at rest
  };
  void feed(double t_s, double c, TripSource source, bool is_signed);
  void start_trip(double t_s, TripSource source, bool is_signed, double start_t_s);
  void end_trip(double end_t_s);
  void update_phase(double t_s, double speed);
  Trip analyse(const Open& open, double end_t_s) const;

  TripDetectorOptions options_;
  std::optional<double> last_speed_t_s_, last_position_t_s_, last_estimate_t_s_;
  std::optional<double> last_fed_t_s_;  // newest sample that reached feed()
  double last_fed_speed_ = 0, last_fed_c_ = 0;  // |c| and c of it
  std::optional<double> last_rest_t_s_;  // newest sample at rest outside a trip
  // (t, s) over the last position_diff_s + stop_hold_s + 2 max_gap_s: for the speed by
  // differences and the positions at a trip's start and end.
  std::deque<std::pair<double, double>> positions_;
  std::optional<double> position_at(double t_s) const;
  std::optional<Open> open_;
  std::deque<std::pair<double, double>> recent_;  // (t, |c|) over phase_window_s
  TripPhase phase_ = TripPhase::kUnknown;
  std::deque<Trip> completed_;
};

// The completed trip as the model's trapezoidal profile, so that the prediction simulates
// the trips actually run. What the trip does not give (its direction from the fallback, a
// ramp it did not show) comes from `fallback` (e.g. the hoist's standard trip) and is named
// in `defaulted`. No profile (with the reason) when the distance or speed is not positive.
struct TripProfileConversion {
  std::optional<model::TripProfile> profile;
  std::string reason;                  // why no profile
  std::vector<std::string> defaulted;  // e.g. "direction", "deceleration_m_per_s2"
};
TripProfileConversion to_trip_profile(const Trip& trip, const model::TripProfile& fallback);

}  // namespace catenary::estimate
