// The alarm policy: which value each alarm of the hoist is given at an evaluation, and when
// an alarm is not evaluated at all (a faulty sensor, an estimate that is not valid). It reads
// the estimates and the latest prediction and updates the alarm engine; the engine decides
// the states (ISA-18.2) and numbers the transitions.
//
// Two policies beside the values (docs/alarms.md "Degraded and held"):
// - a primary alarm (collision, amplitude, resonance, deflection, imbalance, equalizer) is
//   evaluated whatever the source of the operating state, and marked `degraded` (why) while
//   that state does not come from a current speed stream;
// - a condition that persists physically (a groove's deflection, a resonance margin) is
//   *held* outside the operating states in which it can be observed: it keeps the state of
//   its last observation (the engine sees a context in which the rule is meaningful and no
//   value) instead of being suppressed, so a standing fault is one standing alarm over many
//   trips; only the next observation releases or clears it.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "catenary/alarm/alarm_engine.h"
#include "catenary/alarm/alarm_marks.h"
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

  // The marks of an alarm as of the latest evaluation (blank ones for an alarm never seen).
  const alarm::AlarmMarks& marks(const alarm::AlarmId& id) const;
  // The alarms whose marks changed in evaluations since the last call (their retained state
  // is to be published again: a mark is no transition).
  std::vector<alarm::AlarmId> take_marks_changed();
  // The forecast/rope-<k> warnings from a forecast an output published (estimate/forecast, once
  // per trip): each rope's trips to resonance (wire::forecast_alarm_value). Ropes without a
  // rule (no history configured) are left alone.
  void evaluate_forecast(const wire::ForecastPayload& forecast, double now_s, const TransitionSink& emit);

 private:
  struct Policy {
    alarm::OperatingContext ctx;  // what the engine is given for this alarm
    bool held = false;            // no value is an observation now
  };
  // This evaluation's context and marks of one alarm; records a change of its marks.
  Policy decide(const alarm::AlarmId& id, const Estimates& e, double now_s);
  void update(const alarm::AlarmId& id, double value, double now_s, const TransitionSink& emit,
              const std::string& detail = {});

  const config::MonitorConfig& config_;
  alarm::AlarmEngine& engine_;
  std::map<alarm::AlarmId, Policy> policy_;  // this evaluation's, per alarm
  std::map<alarm::AlarmId, alarm::AlarmMarks> marks_;
  std::vector<alarm::AlarmId> marks_changed_;
};

}  // namespace catenary::service
