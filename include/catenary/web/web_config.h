// catenary-web's configuration: catenaryd's own file (hoist, topic prefix, broker: read by
// the daemon's reader, so both read it alike) plus its `web` section, read here with every
// problem named by its key path (docs/web.md, "Configuration").
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "catenary/json/reader.h"
#include "catenary/config/daemon_config.h"

namespace catenary::web {

struct WebOptions {
  std::string listen_address = "127.0.0.1";  // loopback unless configured otherwise
  int port = 8470;
  // Operators and their password hashes (docs/web.md, "Users"). Empty, and no systemd
  // credential `web-users`: the page is read-only.
  std::string users_file;
  double session_lifetime_s = 8 * 3600.0;   // a session ends this long after its login
  double login_failure_delay_s = 1.0;       // a wrong password is answered after this
  double push_interval_s = 1.0;             // the event stream's period (<= 2 s)
  double history_s = 600;                   // how much of the plotted estimates is kept
  int max_event_streams = 16;               // open /api/events at once
  std::string static_dir;                   // the page's files (index.html, app.js, style.css)
  std::string chartjs_dir = "/usr/share/javascript/chart.js";  // Debian's libjs-chart.js
  std::string history_db;                   // the trip history database (default: the daemon's history.path when enabled)
  int curve_points = 25;                    // b values of a predicted-amplitude curve
  double curve_min_interval_s = 30;         // a catenary's curve is recomputed at most this often
  double command_timeout_s = 5;             // wait for catenaryd's event/command reply
  bool cookie_secure = false;               // set when served through a TLS proxy
  // The MQTT session of the page: its own client id; its own user when configured
  // (least privilege: read the published topics, write cmd/alarm/#).
  std::string client_id;
  std::string broker_username;              // empty: the daemon's /broker/username
  std::string broker_password_file;         // empty: the daemon's, or credential mqtt-password
  bool broker_override = false;             // /web/broker/username was given
};

struct WebServiceConfig {
  config::DaemonConfig daemon;  // hoist, prefix, broker, alarm rules (limits for the page)
  WebOptions web;
};

// Reads the `web` section (`section` null: absent, defaults) with relative paths taken from
// base_dir. Problems are added by key path (/web/port: ...); nullopt when there were any.
std::optional<WebOptions> read_web_options(const nlohmann::json* section, const std::string& base_dir,
                                           const config::HoistDescription& hoist, catenary::json::Problems& problems);

// The whole file: catenaryd's reader for the shared part, read_web_options for `web`. On
// failure `error` lists every problem, one per line, with the file and key path.
std::optional<WebServiceConfig> load_web_service_config(const std::string& file, std::string* error);

}  // namespace catenary::web
