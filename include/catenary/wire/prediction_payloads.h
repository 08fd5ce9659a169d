// The JSON of the model's predictions (docs/interface.md "Predictions"): retained on
// prediction/catenary-<k> and prediction/collision/catenary-<k>-<k+1>.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace catenary::wire {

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
};

// prediction/catenary-<k>: t, state_t, sequence, ok, message, max_amplitude_mm,
// imbalance_at_max, time_of_max_s, dominant_hz, f1_hz_at_max, runs, imbalance_band [min, max].
nlohmann::json prediction_json(const CatenaryPredictionPayload& p, double t_s);

// prediction/collision/catenary-<k>-<k+1>: t, sum_mm, clear_spacing_mm, share_pct.
nlohmann::json collision_prediction_json(double sum_mm, double clear_spacing_mm, double t_s);

}  // namespace catenary::wire
