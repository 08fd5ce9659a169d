// The live estimators of one hoist, side by side: fed the samples each channel receives, and
// refreshed at each evaluation into one consistent set of estimates (Estimates) for the
// alarms, the predictions and the published estimate/... topics. No I/O, no clock: the time
// of the refresh is an argument.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "catenary/alarm/operating_context.h"
#include "catenary/config/monitor_config.h"
#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/load_state.h"
#include "catenary/estimate/modal_state.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/ingest/channel_buffer.h"
#include "catenary/ingest/health.h"
#include "catenary/ingest/ingestor.h"

namespace catenary::service {

// One evaluation's estimates. Vectors per rope are indexed k-1.
struct Estimates {
  double t_s = 0;                                   // the clock time of the refresh
  estimate::RotationState rotation;
  alarm::OperatingState operating_state = alarm::OperatingState::kUnknown;
  std::vector<estimate::HarmonicEstimate> sheaves;
  estimate::HarmonicEstimate drum;
  std::optional<double> spectrum_rotation_hz;       // set when the rotation came from a spectrum
  std::vector<ingest::ChannelHealth> health;
  bool pressures_ok = false;                        // every cylinder's sensor healthy
  estimate::TensionEstimate tension;
  estimate::EqualisationEstimate equalisation;
  estimate::LoadStateEstimate load;
  estimate::ModalState modal;
  std::optional<double> payload_kg;                 // the last payload message
  std::vector<double> measured_transverse_mm;       // max |y| received, per catenary
  std::vector<std::optional<double>> transverse_last_t_s;
};

// The operating state the alarm rules see: the tracker's, or unknown when it has no valid
// state or its newest sample is older than stale_after_s at now_s.
alarm::OperatingState operating_state(const estimate::RotationState& rotation, double now_s);

class EstimatorSet {
 public:
  explicit EstimatorSet(const config::MonitorConfig& config);

  // The `new_samples` just stored in `buffer` (channel `channel`), handed to its estimator run
  // by run of present values: a missing sample, or one outside `range` (sensor health flags
  // it: no measurement), breaks the run.
  void feed(ingest::ChannelId channel, const ingest::ChannelBuffer& buffer, std::size_t new_samples,
            const ingest::KindHealthOptions& range);

  // Every estimate at clock time now_s, from what was fed and the ingestor's sensor health.
  const Estimates& refresh(double now_s, const ingest::Ingestor& ingestor);
  const Estimates& current() const { return estimates_; }

 private:
  void push_run(ingest::ChannelId channel, double t0_s, double dt_s, const std::vector<double>& run);

  const config::MonitorConfig& config_;
  estimate::RotationTracker rotation_;
  std::vector<estimate::HarmonicEstimator> sheave_harmonics_;  // index k-1
  estimate::HarmonicEstimator drum_harmonics_;
  estimate::TensionEstimator tension_;
  estimate::EndStopDetector end_stop_;
  estimate::SpectrumAnalyzer spectrum_;
  Estimates estimates_;
};

}  // namespace catenary::service
