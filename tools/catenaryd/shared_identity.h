// What two daemons on one box must not share (docs/daemon.md, "Several hoists on one box"):
// --check-config FILE compares FILE with the other configurations beside it.
#pragma once

#include <string>
#include <vector>

#include "catenary/config/daemon_config.h"

namespace catenary::tools {

// The other configuration files in the directory of `file` (its *.json, not those of
// subdirectories such as hoists/), loaded with config::load_daemon_config, that share with
// `config` (the loaded `file`):
//   - the broker client id on the same broker (host and port): the broker keeps one session
//     per id, and two daemons with it throw each other off;
//   - the topic prefix: their topics, retained alarm states and event ids would mix;
//   - the state directory: both would write one alarms.json and outbox.
// One line each, e.g.
//   /etc/catenaryd/north.json: warning: /broker/client_id "catenaryd-x" is also /etc/catenaryd/catenaryd.json's (both on 127.0.0.1:1883): the broker keeps one session per client id
// in the order of the other files' names. Files that do not load are left out: their own
// --check-config names their problems.
std::vector<std::string> shared_identity_warnings(const std::string& file, const config::DaemonConfig& config);

}  // namespace catenary::tools
