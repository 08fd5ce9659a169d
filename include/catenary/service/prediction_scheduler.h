// When the model runs, and on what: builds a prediction request from the estimates (the live
// b band of every rope, the groove harmonics, the load, the trips actually run), submits it
// to the predictor after the interval or earlier when the state it depends on has moved, and
// keeps the latest result. The trips predicted are the distinct profiles of the last
// prediction.trip_profiles trips the trip detector completed (each with the load state at
// its end); the hoist's standard trip only while none has been seen. Every
// prediction.advisory_interval_s a request also asks for the advisory (the speed envelope).
// No clock of its own: the time is an argument.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "catenary/config/monitor_config.h"
#include "catenary/service/estimator_set.h"
#include "catenary/service/prediction.h"
#include "catenary/service/predictor.h"

namespace catenary::service {

// How long the speed stream must be missing before the standard trip is predicted beside the
// trips seen (s): longer than a dropout of a few blocks, far shorter than a trip.
inline constexpr double kSpeedMissingHoldS = 5;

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
  // The trip profiles the next request predicts, newest first (the standard trip when no
  // trip has been seen).
  std::vector<PredictionTrip> trips() const;

 private:
  void observe(const Estimates& estimates);
  PredictionRequest request_for(const Estimates& estimates, double now_s) const;
  AdvisoryRequest advisory_for() const;
  bool moved_since_last(const PredictionRequest& request) const;

  const config::MonitorConfig& config_;
  Predictor& predictor_;
  std::optional<PredictionResult> latest_;
  std::optional<PredictionRequest> last_request_;
  std::optional<double> last_submit_s_;
  std::optional<double> last_advisory_s_;
  std::optional<model::Load> live_load_;    // the load estimator's, at the last refresh
  std::deque<PredictionTrip> observed_;    // the last trip_profiles trips seen, newest first
  std::optional<PredictionTrip> current_;  // the trip in progress, at its top speed so far
  bool waiting_for_cruise_ = false;        // a trip in progress has not reached its top yet
  bool speed_from_fallback_ = false;       // no current speed stream for kSpeedMissingHoldS
  std::optional<double> speed_missing_since_s_;  // the first refresh without it
  std::uint64_t next_sequence_ = 1;
};

}  // namespace catenary::service
