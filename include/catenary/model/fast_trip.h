// One catenary over a trapezoidal trip, fast (docs/model.md, "The fast trip"): the cruise in
// closed form (cruise_response.h), the acceleration and deceleration by the modal ramp
// integrator (ramp_response.h) or by Newmark, the state (q, q') handed on exactly at each
// change of phase (where c' and with it P jump). The same Galerkin system as simulate_trip;
// a trip costs tens of microseconds instead of ~9 ms of Newmark steps.
//
// A TripPlan holds what does not depend on b (P = b P_A): the phases, each ramp's forcing,
// the cruise's segments and the modes over every tension of a band [b_lo, b_hi], so that a
// band, a resonance curve or an envelope pays for them once. Pure computation, SI; outcomes
// are data.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "catenary/model/cruise_response.h"
#include "catenary/model/excitation.h"
#include "catenary/model/gyroscopic_modes.h"
#include "catenary/model/hoist.h"
#include "catenary/model/ramp_response.h"
#include "catenary/model/speed_profile.h"

namespace catenary::model {

enum class RampMethod {
  kModal,    // ramp_response.h: the default
  kNewmark,  // Newmark at newmark_time_step_s, as simulate_trip (slow; the reference)
};

enum class TripPhase { kAcceleration, kCruise, kDeceleration };
const char* phase_name(TripPhase p);

struct FastTripSettings {
  int mode_count = 16;                 // N
  double damping_ratio = 0;            // modal zeta
  double output_position = 0.5;        // x / L of y
  RampMethod ramps = RampMethod::kModal;
  double newmark_time_step_s = 1e-3;   // RampMethod::kNewmark only
  // Cruise segments: the tension drifts with the hanging length (P_A changes by
  // (n1 rho - n2 rho_w) g / n1 per metre); the cruise is cut into segments of constant P
  // (each at its middle) so that the phase of the highest relevant frequency drifts by at
  // most this much within a segment.
  double cruise_phase_tolerance_rad = 0.01;
  std::string validate() const;        // empty when valid
};

struct FastTripResult {
  bool ok = false;
  std::string message;                 // why not ok
  double max_abs_displacement_m = 0;   // max |y(x_out, t)| over the trip
  double time_of_max_s = 0;            // from the trip's start
  TripPhase phase_of_max = TripPhase::kCruise;
  double cruise_tension_n = 0;         // P halfway along the cruise (the top speed's, triangular)
  std::optional<double> dominant_frequency_hz;  // of y over the cruise, when asked for
};

// The range of eps = 4c/(L omega0) a trip meets for b in [b_lo, b_hi]: from 0 (at rest) to
// its value at the top speed and the lowest tension. nullopt (and *error) when the top speed
// reaches the critical speed sqrt(P/rho) for some b of the band.
std::optional<std::pair<double, double>> gyroscopic_range(const HoistParameters& hoist, const TripProfile& trip,
                                                          double payload_kg, double b_lo, double b_hi,
                                                          std::string* error);

// Why a plan could not be made.
enum class PlanFailure {
  kNone,
  kInvalidInput,    // settings, trip or band
  kCriticalSpeed,   // the top speed reaches sqrt(P/rho) for some b of the band
  kNoModes,         // no mode table for the band's eps (or a shared one that does not fit)
};

// A mode table for plans with these settings over [eps_lo, eps_hi] (0 included), to share.
std::shared_ptr<const ModeTable> shared_mode_table(const FastTripSettings& settings, double eps_lo, double eps_hi,
                                                   std::string* error);

class TripPlan {
 public:
  // table: modes to share with other plans (same N, zeta, output position, covering this
  // plan's eps range); built here when null. nullopt, *error and *failure on invalid
  // settings or trip, the critical speed within the band, or no modes.
  static std::optional<TripPlan> make(const HoistParameters& hoist, const TripProfile& trip, double payload_kg,
                                      const GrooveExcitation& drum, const GrooveExcitation& sheave,
                                      const FastTripSettings& settings, double b_lo, double b_hi,
                                      std::string* error, std::shared_ptr<const ModeTable> table = nullptr,
                                      PlanFailure* failure = nullptr);

  // The trip for b in [b_lo, b_hi]; with dominant, also the cruise's dominant frequency
  // (costs a spectrum). floor_m: the caller needs the maximum only where it reaches floor_m
  // (the worst of a band so far, a limit): cruise segments whose bound is below it are not
  // searched. The result's max_abs_displacement_m is exact when >= floor_m; below it, the
  // trip's maximum is only known to be < floor_m. 0 (the default) is always exact.
  FastTripResult run(double imbalance, bool dominant = false, double floor_m = 0) const;
  // The cruise's dominant frequency at b alone: the value run(b, true) gives when that run is
  // ok, without what it does not need (the maximum's search, the phases after the cruise).
  // nullopt without a cruise, or when the phases up to the cruise's end fail (the critical
  // speed, a response that is not finite).
  std::optional<double> dominant_frequency_hz(double imbalance) const;

  const SpeedProfile& speed() const { return speed_; }
  const std::shared_ptr<const ModeTable>& table() const { return table_; }
  // The cruise's first natural frequency, exact formula, at b (0 without a cruise).
  double cruise_tension_n(double imbalance) const;

 private:
  TripPlan() = default;
  struct Phase {
    TripPhase kind = TripPhase::kCruise;
    double t0_s = 0, t1_s = 0;
    RampForcing ramp;                        // ramps (modal)
    // Cruise: segments of constant P_A, each [start, end) with P_A at its middle.
    std::vector<double> segment_start_s, segment_mean_tension_n;
    double speed_m_per_s = 0;
  };
  bool run_newmark(const Phase& ph, double b, Eigen::VectorXd* q, Eigen::VectorXd* v, Peak* peak) const;
  // run()'s phases; spectrum_only: the cruise's record alone (no peak searched, nothing after
  // the cruise run), for dominant_frequency_hz.
  FastTripResult run_phases(double b, bool dominant, double floor_m, bool spectrum_only) const;

  HoistParameters hoist_;
  TripProfile trip_;
  double payload_kg_ = 0;
  GrooveExcitation drum_, sheave_;
  FastTripSettings settings_;
  double b_lo_ = 1, b_hi_ = 1;
  SpeedProfile speed_ = SpeedProfile::constant(0.0, 1.0);
  std::vector<Phase> phases_;
  std::shared_ptr<const ModeTable> table_;
};

}  // namespace catenary::model
