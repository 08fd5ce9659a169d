// The history section of the configuration (config::HistoryConfig) and the hoist, as the trip
// history's options (history::HistoryOptions): for the daemon and `catenaryd --replay
// --history FILE` alike.
#pragma once

#include <string>

#include "catenary/config/daemon_config.h"
#include "catenary/history/history.h"

namespace catenary::daemon {

// `file` overrides the configured path when not empty.
history::HistoryOptions history_options(const config::DaemonConfig& config, const std::string& file = {});

}  // namespace catenary::daemon
