// The JSON of the model's predictions (docs/interface.md "Predictions"): retained on
// prediction/catenary-<k> and prediction/collision/catenary-<k>-<k+1>.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "catenary/model/hoist.h"
#include "catenary/model/speed_envelope.h"

namespace catenary::wire {

// The trip profile a prediction's maximum came from.
struct PredictedTripPayload {
  int index = 0;                       // in the list of profiles predicted (0: the newest)
  int count = 1;                       // profiles predicted
  std::string source;                  // "observed" or "standard"
  std::string name;
  model::TripProfile profile;
  std::optional<model::Load> load;     // nullopt: not known
  double payload_kg = 0;               // the payload the model carried
};

// What prediction/catenary-<k> says, in its units.
struct CatenaryPredictionPayload {
  std::uint64_t sequence = 0;          // of the request it answers
  double state_t_s = 0;                // time of the state it predicts from
  bool ok = false;
  std::string message;                 // why not ok
  double max_amplitude_mm = 0;         // max over the band of max |y(L/2, t)|
  double imbalance_at_max = 1;         // the b that gave it
  double time_of_max_s = 0;            // from the trip's start
  std::optional<double> dominant_hz;
  double f1_hz_at_max = 0;
  int runs = 0;                        // trips simulated
  std::optional<double> imbalance_min, imbalance_max;  // the band predicted over
  std::optional<PredictedTripPayload> trip;            // the profile that gave the maximum
  std::string phase_of_max;            // "acceleration", "cruise", "deceleration" ("" unknown)
};

// prediction/catenary-<k>: t, state_t, sequence, ok, message, max_amplitude_mm,
// imbalance_at_max, time_of_max_s, dominant_hz, f1_hz_at_max, runs, imbalance_band [min, max],
// phase_of_max, trip {index, of, source, name, cruise_speed_m_per_s, acceleration_m_per_s2,
// deceleration_m_per_s2, distance_m, direction, load, payload_kg}.
nlohmann::json prediction_json(const CatenaryPredictionPayload& p, double t_s);

// prediction/collision/catenary-<k>-<k+1>: t, sum_mm, clear_spacing_mm, share_pct.
nlohmann::json collision_prediction_json(double sum_mm, double clear_spacing_mm, double t_s);

// What estimate/advisory says besides the envelope itself.
struct AdvisoryPayload {
  std::uint64_t sequence = 0;          // of the prediction request it came with
  double state_t_s = 0;
  double present_speed_m_per_s = 0;    // the speed the per-rope safe b is for
  double clear_spacing_mm = 0;
  double collision_warning_pct = 0, amplitude_warning_mm = 0;
  std::vector<int> catenaries;         // k of each column, in order
};

// estimate/advisory: t, state_t, sequence, ok, message, present_speed_m_per_s, clear_spacing_mm,
// collision_warning_pct, amplitude_warning_mm, catenaries, rows [{speed_m_per_s, load,
// max_amp_mm [], b_at_max [], pair_pct [], within_limits}], safe_speeds_m_per_s [[from, to]],
// advisory_speed_m_per_s, safe_b [{catenary, ranges [[from, to]]}], trips.
nlohmann::json advisory_json(const AdvisoryPayload& p, const model::SpeedEnvelope& e, double t_s);

}  // namespace catenary::wire
