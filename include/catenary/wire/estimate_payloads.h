// The JSON of the live estimates and the predictions (docs/interface.md "Estimates" and
// "Predictions"). Pure encoding: the values are the estimators' and the model's, in the
// units their field names carry; non-finite numbers are written as null. The text is what
// json::dump_payload writes for the same value (compact, members sorted by key), written
// directly: these go out every second.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/fallback_state.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/load_state.h"
#include "catenary/estimate/modal_state.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/estimate/trip_detector.h"
#include "catenary/ingest/health.h"
#include "catenary/ingest/rejection.h"

namespace catenary::wire {

// estimate/rotation: t, valid, reason, source, speed_m_per_s, accel_m_per_s2, rotation_hz,
// state (the operating state the alarms use: "stopped", "accelerating", ...), state_source
// ("speed", "fallback", "none"), degraded (why the fallback gives the state, or null), and
// fallback {valid, state, speed_m_per_s, confidence, reason}: the fallback's own view.
struct OperatingStateView {
  const char* state = "unknown";
  const char* source = "none";
  std::string degraded;
  const estimate::FallbackEstimate* fallback = nullptr;
};
std::string rotation_json(const estimate::RotationState& r, bool valid, const OperatingStateView& state);

// event/trip: start_t, end_t, cruise_start_t, cruise_end_t, direction ("up", "down" or
// null), load ("empty", "full" or null), cruise_speed_m_per_s, peak_speed_m_per_s,
// accel_m_per_s2, decel_m_per_s2, distance_m, source ("speed", "position", "spectrum"),
// degraded (null or why).
std::string trip_json(const estimate::Trip& trip, const std::optional<model::Load>& load);

// estimate/transverse/catenary-<k>: t, valid (a sample within the last 10 s), amplitude_mm
// (the largest |y| over window_s), window_s.
std::string transverse_json(double t_s, bool valid, double amplitude_mm, double window_s);

// estimate/groove/sheave-<k> and /drum: t, valid, reason, source, deflection_amplitude_mm,
// rotation_hz, turns, residual_rms_mm, samples, harmonics [{n, amplitude_mm, phase_deg}],
// limit_mm (the hoist's groove deflection limit).
std::string groove_json(const estimate::HarmonicEstimate& e, double t_s, double limit_mm);

// estimate/tension: t, valid, reason, mean_tension_n, band_covered_s, ropes [{rope,
// tension_n, imbalance, imbalance_min, imbalance_max}], load ("empty", "full" or null),
// load_source, equalizer_valid, equalizer_reason, cylinders [{cylinder, decidable,
// stopped_equalising, elasticity, correlation}].
std::string tension_json(const estimate::TensionEstimate& tension, const estimate::LoadStateEstimate& load,
                         const estimate::EqualisationEstimate& equalisation);

// estimate/modal/catenary-<k>: t, valid, tension_n, rotation_source, speed_m_per_s,
// rotation_hz, f_hz [f_1..], modes [{mode, f_hz, harmonic, excitation_hz, margin_pct,
// sheave_amplitude_mm, drum_amplitude_mm}].
std::string modal_json(const estimate::ModalState& modal, const estimate::CatenaryModalState& catenary,
                       double t_s);

// One sensor problem of estimate/health: {channel, problem}.
struct HealthProblemLine {
  std::string channel;
  std::string problem;
};

// estimate/health: t, messages, accepted_messages, accepted_samples, rejected {reason:
// count}, seq_gaps, time_gaps, problems [{channel, problem}], predictions_applied,
// alarm_transitions, refused_samples, last_refusal, dropped {oversize, inbox_full}.
// refused_samples counts the samples the estimators refused (off-rate blocks, times out of
// order), last_refusal names the latest with its channel (or null).
struct EstimatorRefusals {
  std::uint64_t samples = 0;
  std::string last;
};
// Messages the MQTT client dropped before the pipeline saw them (totals since the start):
// payloads over broker/max_payload_bytes, and messages beyond the inbox's count or byte bound
// (docs/mqtt.md). They are not in `messages`: nothing of them was read.
struct ClientDrops {
  std::uint64_t oversize = 0;
  std::uint64_t inbox_full = 0;
};
std::string health_json(const ingest::IngestCounters& counters, const std::vector<HealthProblemLine>& problems,
                        double t_s, std::uint64_t predictions_applied, std::uint64_t alarm_transitions,
                        const EstimatorRefusals& refusals, const ClientDrops& dropped = {});

}  // namespace catenary::wire
