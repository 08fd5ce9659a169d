// catenaryd's configuration file (config/catenaryd.json, documented in docs/configuration.md)
// read into plain structs: the broker section (the daemon turns it into the MQTT client's
// options), the monitor section the pipeline takes, the state directory and the log level.
// Every problem is named by its key path; nothing runs on a half-valid file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "catenary/config/monitor_config.h"
#include "catenary/json/reader.h"
#include "catenary/sparkplug/config.h"

namespace catenary::config {

// The broker section as written (relative paths already resolved). Only the types are
// checked when it is read; the MQTT adapter checks the values when the daemon turns this
// into its options (one set of rules, mqtt::Options::validate).
struct BrokerConfig {
  std::string host;
  int port = 1883;
  std::string client_id;                  // default catenaryd-<site>-<hoist>
  int keepalive_s = 30;
  int read_interval_ms = 50;              // mqtt::Options::read_interval_ms
  std::string username;                   // empty: anonymous
  std::string password_file;              // empty: none (or the systemd credential)
  std::uint32_t session_expiry_s = 86400;
  double reconnect_min_s = 0.5;
  double reconnect_max_s = 30;
  std::size_t max_payload_bytes = 256 * 1024;
  struct Tls {
    bool enabled = false;                 // a "tls" section is present
    std::string ca_file, ca_dir, cert_file, key_file;
    bool insecure_skip_verify = false;
  } tls;
};

// The trip history (docs/history.md): an SQLite file the daemon writes trip by trip, the
// forecast it publishes (estimate/forecast) and its forecast/rope-<k> warnings.
struct HistoryConfig {
  bool enabled = false;
  std::string path;                       // resolved; default <state_dir>/history.sqlite
  std::optional<double> retention_days;   // drop trips older than this before the newest
  std::optional<double> retention_mib;    // keep the database below this many MiB
  int baseline_trips = 3;                 // the first K trips form the commissioning baseline
  double forecast_warn_trips = 5;         // forecast/rope-<k> warns at or below this many trips
  int forecast_window_trips = 10;         // the newest this many trips make the trend
  int forecast_min_trips = 4;             // fewer: no forecast
  OptionProblems problems() const;
};

struct DaemonConfig {
  std::string file;                      // where it was read from
  std::string hoist_file;                // resolved path
  BrokerConfig broker;
  MonitorConfig monitor;
  // The `sparkplug` section and the channels read from Sparkplug gateways (docs/sparkplug.md):
  // which outputs publish (native, sparkplug, both) and the edge node's ids.
  sparkplug::SparkplugOptions sparkplug;
  std::string state_dir;
  HistoryConfig history;
  std::string log_level = "info";        // trace, debug, info, warn, error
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

// Turns the history on and adds its forecast/rope-<k> warnings to the alarm rules (once):
// what an enabled history section does, and `catenaryd --replay --history FILE`.
void add_forecast_rules(DaemonConfig& config);

// Adds each of `found` to `problems` at base_path + "/" + the key its field was read from:
// `keys` maps a field ("window_s") to its key below base_path ("harmonic_window_s"); a field
// not in `keys` keeps its own name.
void add_option_problems(const OptionProblems& found, const std::string& base_path,
                         const std::vector<std::pair<std::string, std::string>>& keys,
                         json::Problems& problems);

}  // namespace catenary::config
