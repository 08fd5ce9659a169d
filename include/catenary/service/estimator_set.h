// The live estimators of one hoist, side by side: fed the samples each channel receives, and
// refreshed at each evaluation into one consistent set of estimates (Estimates) for the
// alarms, the predictions and the published estimate/... topics. No I/O, no clock: the time
// of the refresh is an argument.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "catenary/alarm/operating_context.h"
#include "catenary/config/monitor_config.h"
#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/pressure_bins.h"
#include "catenary/estimate/fallback_state.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/load_state.h"
#include "catenary/estimate/modal_state.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/estimate/trip_detector.h"
#include "catenary/ingest/channel_buffer.h"
#include "catenary/ingest/health.h"
#include "catenary/ingest/ingestor.h"

namespace catenary::service {

// Where the operating state came from.
enum class StateSource {
  kNone,      // unknown
  kSpeed,     // the speed (or position) stream: the rotation tracker
  kFallback,  // without a current speed stream: the groove spectrum and the cylinder pressures
};
const char* to_string(StateSource source);  // "none", "speed", "fallback"

// One evaluation's estimates. Vectors per rope are indexed k-1.
struct Estimates {
  double t_s = 0;                                   // the clock time of the refresh
  estimate::RotationState rotation;
  // The operating state the alarms use: the tracker's while its stream is current, else the
  // fallback's (state_source says which; `degraded` why the fallback is used).
  alarm::OperatingState operating_state = alarm::OperatingState::kUnknown;
  StateSource state_source = StateSource::kNone;
  std::string degraded;                             // empty unless state_source is kFallback
  estimate::FallbackEstimate fallback;              // the fallback's own view, always kept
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
  std::vector<double> measured_transverse_mm;       // max |y| over the harmonic window, per catenary
  std::vector<std::optional<double>> transverse_last_t_s;
  std::vector<bool> transverse_current;             // a transverse sample in the last 10 s
  // Trips that ended since the previous refresh (from the speed or position stream; from the
  // fallback only while those are silent).
  std::vector<estimate::Trip> completed_trips;
  // The speed (or position) stream's trip in progress and its live phase.
  estimate::TripPhase trip_phase = estimate::TripPhase::kUnknown;
  std::optional<estimate::TripInProgress> trip_in_progress;
  // Samples the estimators refused (off-rate blocks, non-increasing times), since the start.
  std::uint64_t refused_samples = 0;
  std::string last_refusal;                         // the latest reason, with its channel
};

// The operating state the alarm rules see: the tracker's, or unknown when it has no valid
// state or its newest sample is older than stale_after_s at now_s.
alarm::OperatingState operating_state(const estimate::RotationState& rotation, double now_s);

class EstimatorSet {
 public:
  explicit EstimatorSet(const config::MonitorConfig& config);

  // Takes every window and estimate of `old` (built from a configuration whose estimation
  // inputs equal this one's: window_inputs.h) and keeps this set's configuration: a reload
  // that keeps the hoist keeps what was learnt. `old` is left moved from: only to be destroyed.
  void take_windows(EstimatorSet&& old);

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
  void push_mean_tension(double t_s);
  void count(ingest::ChannelId channel, const estimate::PushResult& result);
  void keep_transverse(std::size_t catenary, double t_s, double amplitude_mm);

  const config::MonitorConfig* config_;  // a pointer: take_windows() keeps its own
  estimate::RotationTracker rotation_;
  std::vector<estimate::HarmonicEstimator> sheave_harmonics_;  // index k-1
  estimate::HarmonicEstimator drum_harmonics_;
  estimate::TensionEstimator tension_;
  estimate::EndStopDetector end_stop_;
  estimate::PressureBins pressure_bins_;  // the end-stop detector's time-aligned snapshots
  estimate::TripDetector trips_;
  estimate::FallbackStateEstimator fallback_;
  estimate::SpectrumAnalyzer spectrum_;
  std::optional<double> last_mean_tension_t_s_;
  // Per catenary, (t, |y|) candidates for the window's maximum (a monotonic deque).
  std::vector<std::deque<std::pair<double, double>>> transverse_;
  Estimates estimates_;
  std::vector<double> run_;  // feed()'s run of present values
};

}  // namespace catenary::service
