// Predicting each catenary's vibration for the present state: the model run over the trip
// for the live imbalance band, groove harmonics and load. Pure computation (no I/O, no clock):
// the daemon runs it on a worker thread, replay runs it inline.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "catenary/model/excitation.h"
#include "catenary/model/hoist.h"
#include "catenary/model/simulation.h"

namespace catenary::service {

struct CatenaryPredictionInput {
  int catenary = 0;                        // k, 1-based
  double imbalance_min = 1, imbalance_max = 1;  // the live b_k band
  std::vector<model::Harmonic> sheave;     // head sheave k's groove harmonics (SI)
};

struct PredictionRequest {
  std::uint64_t sequence = 0;              // increasing; a result carries its request's
  double t_s = 0;                          // the state's time (clock of the monitor)
  model::HoistParameters hoist;
  model::TripProfile trip;
  double payload_kg = 0;
  std::vector<model::Harmonic> drum;       // the drum's groove harmonics (SI)
  std::vector<CatenaryPredictionInput> catenaries;
  model::SimulationSettings settings;      // N, dt, damping; record_series is ignored
  int band_points = 7;                     // b values across each band, plus resonant ones
};

struct CatenaryPrediction {
  int catenary = 0;
  bool ok = false;
  std::string message;                     // why not ok
  double max_amplitude_m = 0;              // max over the band of max |y(L/2, t)|
  double imbalance_at_max = 1;             // the b that gave it
  double time_of_max_s = 0;                // from the trip's start
  std::optional<double> dominant_hz;       // at that b, over the constant-speed part
  double f1_hz_at_max = 0;                 // exact f1 at cruise for that b
  int runs = 0;                            // trips simulated
};

struct PredictionResult {
  std::uint64_t sequence = 0;
  double t_s = 0;
  bool ok = false;                         // every catenary ok
  std::string message;
  std::vector<CatenaryPrediction> catenaries;
};

// The b values simulated for one band: band_points evenly from min to max, and every b in
// the band at which the exact f1 or f2 at cruise equals an excitation harmonic m f_rot
// (m = 1..5) present at the sheave or the drum: the undamped response peaks sharply there,
// so an even grid alone could step over the worst case.
std::vector<double> band_samples(const PredictionRequest& request,
                                 const CatenaryPredictionInput& catenary);

PredictionResult predict(const PredictionRequest& request);

}  // namespace catenary::service
