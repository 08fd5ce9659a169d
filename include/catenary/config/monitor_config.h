// What the monitoring pipeline (service::Monitor) is configured with: the hoist, its topic
// prefix and channel map, buffers, sensor health, estimation, prediction and alarm rules.
// Plain structs with named defaults; each section checks itself (problems()) and the
// configuration reader adds the key path (docs/configuration.md).
#pragma once

#include <string>
#include <vector>

#include "catenary/alarm/alarm_rule.h"
#include "catenary/config/hoist_file.h"
#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/ingest/channel_buffer.h"
#include "catenary/ingest/health.h"
#include "catenary/option_problems.h"
#include "catenary/wire/payload_decoder.h"
#include "catenary/wire/topic_map.h"

namespace catenary::config {

struct PredictionConfig {
  double interval_s = 60;               // rerun at least this often (clock time)
  double min_interval_s = 10;           // and never more often than this
  double imbalance_change = 0.01;       // rerun early when a b_k band edge moved by this
  double amplitude_change_mm = 0.25;    // or a groove harmonic amplitude by this
  int band_points = 7;                  // b values simulated across each rope's band
  int mode_count = 16;                  // N
  double time_step_s = 1e-3;            // dt
  double damping_ratio = 0.0;           // modal zeta (0 reproduces the paper)
  double stale_after_s = 300;           // the `model/prediction` alarm past this age
  double min_harmonic_mm = 0.05;        // harmonics below this are left out of the model
  int trip_profiles = 4;                // the last this many trips seen are predicted (distinct ones)
  // The advisory (estimate/advisory): computed with a prediction at most this often (0: never),
  // over cruise speeds from creep to max (0: the standard trip's or the fastest trip seen).
  double advisory_interval_s = 300;
  double advisory_creep_speed_m_per_s = 0.5;
  double advisory_max_speed_m_per_s = 0;

  OptionProblems problems() const;
};

struct EstimationConfig {
  double publish_interval_s = 1.0;      // estimate/... and alarm evaluation period
  double startup_grace_s = 30;          // channels never received raise no alarm before this
  double resonance_min_excitation_mm = 0.1;  // a harmonic counts as present above this
  estimate::RotationTrackerOptions rotation;
  estimate::HarmonicOptions harmonics;
  estimate::TensionOptions tension;
  estimate::EndStopOptions end_stop;

  // Its own fields, then each estimator's, named "rotation/...", "harmonics/...", ...
  OptionProblems problems() const;
  bool operator==(const EstimationConfig&) const = default;  // a reload compares them (service/window_inputs.h)
};

// How operator commands (cmd/...) are checked before they act (docs/interface.md
// "Commands"): a retained command is always refused.
struct CommandConfig {
  // A command whose "t" is more than this before (or after) the clock is refused: a command
  // queued at the broker while the service was away must not act on a later episode.
  // 0 turns the check off.
  double max_age_s = 60;
  // When true, every command must carry "t", and every ack and shelve must name the episode
  // it means ("event_id" or "since"). When false, those fields are checked when present.
  bool strict = false;

  OptionProblems problems() const;
};

struct MonitorConfig {
  HoistDescription hoist;
  std::string topic_prefix;              // e.g. catenary/yaoqiao/main
  wire::TopicMapConfig topics;
  ingest::BufferOptions buffers;
  ingest::HealthOptions health = ingest::HealthOptions::defaults();
  wire::DecodeOptions decode;
  EstimationConfig estimation;
  PredictionConfig prediction;
  CommandConfig commands;
  std::vector<alarm::AlarmRule> rules;   // one per alarm identity of the hoist
  // "wall" (false, default): the clock for staleness and alarm times is the caller's (the
  // wall clock live). "event" (true): it runs ahead to the newest sample time when the
  // samples run ahead of it, for feeding a recorded log through a broker faster than real
  // time.
  bool event_clock = false;
};

}  // namespace catenary::config
