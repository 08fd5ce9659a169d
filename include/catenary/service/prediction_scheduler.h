// When the model runs, and on what: builds a prediction request from the estimates (the live
// b band of every rope, the groove harmonics, the load), submits it to the predictor after
// the interval or earlier when the state it depends on has moved, and keeps the latest
// result. No clock of its own: the time is an argument.
#pragma once

#include <cstdint>
#include <optional>

#include "catenary/config/monitor_config.h"
#include "catenary/service/estimator_set.h"
#include "catenary/service/prediction.h"
#include "catenary/service/predictor.h"

namespace catenary::service {

class PredictionScheduler {
 public:
  // Both outlive the scheduler.
  PredictionScheduler(const config::MonitorConfig& config, Predictor& predictor);

  // Submits a request for the state of `estimates` at now_s when one is due and the
  // predictor is free; nothing while the tension or a sheave's harmonics are not valid.
  // True when it submitted.
  bool schedule(const Estimates& estimates, double now_s);

  // A finished result not yet taken; it becomes latest().
  std::optional<PredictionResult> take();

  const PredictionResult* latest() const { return latest_ ? &*latest_ : nullptr; }
  // The request the latest submission carried (its bands, for the published prediction).
  const PredictionRequest* last_request() const { return last_request_ ? &*last_request_ : nullptr; }
  std::optional<double> last_submit_s() const { return last_submit_s_; }

 private:
  PredictionRequest request_for(const Estimates& estimates, double now_s) const;
  bool moved_since_last(const PredictionRequest& request) const;

  const config::MonitorConfig& config_;
  Predictor& predictor_;
  std::optional<PredictionResult> latest_;
  std::optional<PredictionRequest> last_request_;
  std::optional<double> last_submit_s_;
  std::uint64_t next_sequence_ = 1;
};

}  // namespace catenary::service
