// Predicting each catenary's vibration for the present state: the worst trip over the live
// imbalance band, groove harmonics and load, for each trip profile actually run. Pure
// computation (no I/O, no clock): the daemon runs it on a worker thread, replay runs it
// inline. The physics is the model's (model/fast_trip.h, model/band_samples.h); this only
// orchestrates.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/fast_trip.h"
#include "catenary/model/hoist.h"
#include "catenary/model/simulation.h"
#include "catenary/model/speed_envelope.h"

namespace catenary::service {

struct CatenaryPredictionInput {
  int catenary = 0;                        // k, 1-based
  double imbalance_min = 1, imbalance_max = 1;  // the live b_k band
  std::vector<model::Harmonic> sheave;     // head sheave k's groove harmonics (SI)
};

// Where a predicted trip profile came from.
enum class TripProfileSource {
  kStandard,  // the hoist file's standard trip (no trip seen yet)
  kObserved,  // a trip the trip detector saw on the speed (or position) stream
  kCurrent,   // the trip in progress, at its cruise so far (the standard trip's shape otherwise)
};
const char* to_string(TripProfileSource source);  // "standard", "observed", "current"

// One trip profile to predict: the profile and its load.
struct PredictionTrip {
  model::TripProfile trip;
  double payload_kg = 0;
  std::string name;                        // free text, reported back ("" allowed)
  TripProfileSource source = TripProfileSource::kStandard;
  std::optional<model::Load> load;         // the load state it ran with, when known
};

// The advisory to compute with a prediction (docs/interface.md, "estimate/advisory"): the
// speed envelope (model/speed_envelope.h) of the request's bands and harmonics, for every
// cruise speed from creep to max in steps, both loads, over the trip shape given.
struct AdvisoryRequest {
  model::TripProfile shape;                // distance, ramps, direction (its speed is ignored)
  double creep_speed_m_per_s = 0.5, max_speed_m_per_s = 0, speed_step_m_per_s = 0.1;
  double present_speed_m_per_s = 0;        // the per-rope safe b is for this cruise speed
  double clear_spacing_m = 0;
  double collision_warning_fraction = 0.6; // a pair's sum against this share of the spacing
  double amplitude_warning_m = 0.04;       // each catenary against this
  double b_from = 0.7, b_to = 1.3, b_step = 0.01;  // the grid of the per-rope safe b
};

struct PredictionRequest {
  std::uint64_t sequence = 0;              // increasing; a result carries its request's
  double t_s = 0;                          // the state's time (clock of the monitor)
  model::HoistParameters hoist;
  // The trip to predict, or, when `trips` is not empty, the trips actually run (cruise
  // speeds, load states): each catenary's prediction is its worst over all of them.
  model::TripProfile trip;
  double payload_kg = 0;
  std::vector<PredictionTrip> trips;
  std::vector<model::Harmonic> drum;       // the drum's groove harmonics (SI)
  std::vector<CatenaryPredictionInput> catenaries;
  model::SimulationSettings settings;      // N, damping, output position (dt: Newmark ramps only)
  int band_points = 7;                     // b values across each band, plus resonant ones
  model::RampMethod ramps = model::RampMethod::kModal;
  std::optional<AdvisoryRequest> advisory; // compute the advisory too (costs ~0.5 s, paper's hoist)
};

struct CatenaryPrediction {
  int catenary = 0;
  bool ok = false;
  std::string message;                     // why not ok
  double max_amplitude_m = 0;              // max over the band and the trips of max |y(L/2, t)|
  double imbalance_at_max = 1;             // the b that gave it
  double time_of_max_s = 0;                // from that trip's start
  std::optional<double> dominant_hz;       // at that b, over that trip's cruise
  double f1_hz_at_max = 0;                 // exact f1 at that trip's cruise for that b
  int runs = 0;                            // trips computed (all profiles)
  // The trip that gave the maximum: its index in the request's trip list (0 when the
  // request names a single trip), the profile and load, and its name.
  int trip_index = 0;
  model::TripProfile trip;
  double payload_kg = 0;
  std::string trip_name;
  model::TripPhase phase_of_max = model::TripPhase::kCruise;
};

struct PredictionResult {
  std::uint64_t sequence = 0;
  double t_s = 0;
  bool ok = false;                         // every catenary ok
  std::string message;
  std::vector<CatenaryPrediction> catenaries;
  std::optional<model::SpeedEnvelope> advisory;  // when the request asked for it
};

// The model's envelope request for a prediction request's advisory (its bands, harmonics
// and settings). Requires request.advisory.
model::EnvelopeRequest advisory_envelope_request(const PredictionRequest& request);

// The trips a request predicts: its list, or the single trip and payload.
std::vector<PredictionTrip> prediction_trips(const PredictionRequest& request);

// The b values computed for one band and trip (model::band_samples): band_points evenly
// across it and every b in it at which an exact f_n at cruise meets a harmonic m f_rot of an
// order present at the sheave or the drum. trip_index into prediction_trips(request).
std::vector<double> band_samples(const PredictionRequest& request, const CatenaryPredictionInput& catenary,
                                 size_t trip_index = 0);

PredictionResult predict(const PredictionRequest& request);

}  // namespace catenary::service
