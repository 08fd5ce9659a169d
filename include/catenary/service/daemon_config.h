// catenaryd's configuration file (config/catenaryd.json, documented in docs/configuration.md):
// the hoist, the broker, topics and channel mapping, cylinders, estimation and prediction
// settings, alarm limits, the state directory and the log level. Every problem is named by
// its key path; nothing runs on a half-valid file.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "catenary/alarm/alarm_rule.h"
#include "catenary/config/hoist_file.h"
#include "catenary/estimate/end_stop_detector.h"
#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/tension_estimator.h"
#include "catenary/json/reader.h"
#include "catenary/ingest/channel_buffer.h"
#include "catenary/ingest/health.h"
#include "catenary/ingest/payload_decoder.h"
#include "catenary/ingest/topic_map.h"
#include "catenary/mqtt/client.h"

namespace catenary::service {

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
};

struct EstimationConfig {
  double publish_interval_s = 1.0;      // estimate/... and alarm evaluation period
  double startup_grace_s = 30;          // channels never received raise no alarm before this
  double resonance_min_excitation_mm = 0.1;  // a harmonic counts as present above this
  estimate::RotationTrackerOptions rotation;
  estimate::HarmonicOptions harmonics;
  estimate::TensionOptions tension;
  estimate::EndStopOptions end_stop;
};

struct DaemonConfig {
  std::string file;                      // where it was read from
  std::string hoist_file;                // resolved path
  config::HoistDescription hoist;
  std::string topic_prefix;              // e.g. catenary/yaoqiao/main
  mqtt::Options broker;                  // host, port, client id, TLS, credentials, session
  std::string password_file;             // as configured (the password is read at start)
  ingest::TopicMapConfig topics;
  ingest::BufferOptions buffers;
  ingest::HealthOptions health = ingest::HealthOptions::defaults();
  ingest::DecodeOptions decode;
  EstimationConfig estimation;
  PredictionConfig prediction;
  std::vector<alarm::AlarmRule> rules;   // one per alarm identity of the hoist
  std::string state_dir;
  std::string log_level = "info";        // trace, debug, info, warn, error
  // "wall" (default): the clock for staleness and alarm times is the caller's (the wall
  // clock live). "event": it runs ahead to the newest sample time when the samples run
  // ahead of it, for feeding a recorded log through a broker faster than real time.
  bool event_clock = false;
};

// Reads and validates a configuration file. Relative paths in it (hoist file, TLS files,
// password file, state directory) are taken from the file's directory. On failure `error`
// lists every problem, one per line, each with the file and the key path.
std::optional<DaemonConfig> load_daemon_config(const std::string& file, std::string* error);

// The same on a parsed document (what load_daemon_config does after reading the file):
// relative paths are taken from base_dir (the hoist file is still read from disk); every
// problem is added to `problems` by key path. DaemonConfig::file is left empty.
std::optional<DaemonConfig> read_daemon_config(const nlohmann::json& doc, const std::string& base_dir,
                                              json::Problems& problems);

}  // namespace catenary::service
