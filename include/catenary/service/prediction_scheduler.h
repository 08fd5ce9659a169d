// When the model runs, and on what: builds a prediction request from the estimates (the live
// b band of every rope, the groove harmonics, the load, the trips actually run), submits it
// to the predictor after the interval or earlier when the state it depends on has moved, and
// keeps the latest result. The trips predicted are the distinct profiles of the last
// prediction.trip_profiles trips the trip detector completed (each with the load state at
// its end) and the trip in progress from its top speed until it ends; the hoist's standard
// trip only while none has been seen, or the speed stream has been missing for
// kSpeedMissingHoldS. Every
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
#include "catenary/service/predictor_watch.h"

namespace catenary::service {

// How long the speed stream must be missing before the standard trip is predicted beside the
// trips seen (s): longer than a dropout of a few blocks, far shorter than a trip.
inline constexpr double kSpeedMissingHoldS = 5;

// A model run busy for longer than this many prediction intervals counts as a hung worker
// (daemon/predictor): one interval late is a slow run, the second says no result is coming.
inline constexpr double kPredictorStuckIntervals = 2;

class PredictionScheduler {
 public:
  // Both outlive the scheduler.
  PredictionScheduler(const config::MonitorConfig& config, Predictor& predictor);

  // Takes the state of `old` (the trips seen, the latest result and request, the submission
  // times) and keeps this scheduler's configuration and predictor: a reload that keeps the
  // hoist keeps predicting the trips it saw. `old` is left moved from: only to be destroyed.
  void take_state(PredictionScheduler&& old);

  // Submits a request for the state of `estimates` at now_s when one is due and the
  // predictor is free; nothing while the tension or a sheave's harmonics are not valid.
  // True when it submitted.
  bool schedule(const Estimates& estimates, double now_s);

  // A finished result not yet taken, at now_s; it becomes latest(). A result of a request
  // this scheduler did not make (the run under way when a reload changed the hoist) is
  // dropped: it answers for another hoist.
  std::optional<PredictionResult> take(double now_s);

  // The run under way at now_s against kPredictorStuckIntervals prediction intervals.
  PredictorVerdict predictor_verdict(double now_s) const {
    return watch_.check(now_s, kPredictorStuckIntervals * config_->prediction.interval_s);
  }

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

  // Pointers: take_state() keeps its own.
  const config::MonitorConfig* config_;
  Predictor* predictor_;
  std::optional<PredictionResult> latest_;
  std::optional<PredictionRequest> last_request_;
  std::optional<double> last_submit_s_;
  std::optional<double> first_submit_s_;  // results asked for before are not ours
  std::optional<double> last_advisory_s_;
  std::optional<model::Load> live_load_;    // the load estimator's, at the last refresh
  std::deque<PredictionTrip> observed_;    // the last trip_profiles trips seen, newest first
  std::optional<PredictionTrip> current_;  // the trip in progress, at its top speed so far
  bool waiting_for_cruise_ = false;        // a trip in progress has not reached its top yet
  std::optional<double> open_trip_start_t_s_;  // start of the trip in progress, last seen with a phase
  bool speed_from_fallback_ = false;       // no current speed stream for kSpeedMissingHoldS
  std::optional<double> speed_missing_since_s_;  // the first refresh without it
  std::uint64_t next_sequence_ = 1;
  PredictorWatch watch_;
};

}  // namespace catenary::service
