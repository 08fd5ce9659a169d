// The alarm policy: which value each alarm of the hoist is given at an evaluation, and when
// an alarm is not evaluated at all (a faulty sensor, an estimate that is not valid). It reads
// the estimates and the latest prediction and updates the alarm engine; the engine decides
// the states (ISA-18.2) and numbers the transitions.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/config/monitor_config.h"
#include "catenary/service/estimator_set.h"
#include "catenary/service/prediction.h"
#include "catenary/wire/forecast_payload.h"

namespace catenary::service {

// Receives each engine call's transitions at once, while the engine's states are still those
// the transitions produced (a state published with its transition must be that one).
using TransitionSink = std::function<void(std::vector<alarm::AlarmTransition>&&)>;

// What the model alarm (`model/prediction`) looks at.
struct PredictionStatus {
  const PredictionResult* latest = nullptr;  // the latest result taken, if any
  std::optional<double> last_submit_s;       // when the last request was submitted
};

class AlarmEvaluator {
 public:
  // Both outlive the evaluator.
  AlarmEvaluator(const config::MonitorConfig& config, alarm::AlarmEngine& engine);

  // Every alarm at clock time now_s (start_s: when the monitor started, for the start-up
  // grace of sensors never heard from): the operating context first, then the values, then
  // the engine's deadlines. Transitions go to `emit` in that order.
  void evaluate(const Estimates& estimates, const PredictionStatus& prediction, double now_s, double start_s,
                const TransitionSink& emit);

 // The forecast/rope-<k> warnings from a forecast an output published (estimate/forecast, once
  // per trip): each rope's trips to resonance (wire::forecast_alarm_value). Ropes without a
  // rule (no history configured) are left alone.
  void evaluate_forecast(const wire::ForecastPayload& forecast, double now_s, const TransitionSink& emit);

 private:
  void update(const alarm::AlarmId& id, double value, double now_s, alarm::OperatingContext ctx,
              const TransitionSink& emit, const std::string& detail = {});

  const config::MonitorConfig& config_;
  alarm::AlarmEngine& engine_;
};

}  // namespace catenary::service
