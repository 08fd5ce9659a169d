// Whether the model run under way has lasted too long: the prediction worker hung (or a
// model far too big for the machine), which the alarm daemon/predictor tells SCADA long
// before the systemd watchdog gives up on it (docs/daemon.md "systemd"). Pure: the times of
// the submission, of the result and of the check are arguments.
#pragma once

#include <optional>

namespace catenary::service {

struct PredictorVerdict {
  bool stuck = false;                  // running for longer than the limit
  std::optional<double> running_s;     // how long the run under way has lasted
  std::optional<double> last_run_s;    // how long the last finished run took
};

class PredictorWatch {
 public:
  // A request went to the predictor at t_s: the run starts.
  void started(double t_s) { started_s_ = t_s; }
  // The predictor was seen busy at t_s: a run of another scheduler (before a reload) whose
  // start is not known is watched from t_s; a run already watched keeps its start.
  void seen_busy(double t_s) {
    if (!started_s_) started_s_ = t_s;
  }
  // Its result was taken at t_s.
  void finished(double t_s) {
    if (started_s_) last_run_s_ = t_s - *started_s_;
    started_s_.reset();
  }
  bool running() const { return started_s_.has_value(); }

  // At now_s: stuck once the run has lasted more than limit_s.
  PredictorVerdict check(double now_s, double limit_s) const {
    PredictorVerdict v;
    v.last_run_s = last_run_s_;
    if (!started_s_) return v;
    v.running_s = now_s - *started_s_;
    v.stuck = *v.running_s > limit_s;
    return v;
  }

 private:
  std::optional<double> started_s_;
  std::optional<double> last_run_s_;
};

}  // namespace catenary::service
