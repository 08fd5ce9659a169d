// What the live windows (the ingest buffers, the estimators' windows, the trips the
// prediction scheduler saw) were built from: a reload whose configuration leaves all of it
// as it was keeps them (Monitor::take_windows) instead of going blind for a window's length.
// The inputs are the hoist (the hoist file's content, as read), the channel map (topics,
// scales and offsets, which inputs are listened to), the buffers, the sensor health and
// decode limits, the estimation section (the cylinders among them) and the clock mode.
// Alarm rules, delays and severities, the prediction and the command sections are not among
// them: a change there keeps the windows.
#pragma once

#include <string>

#include "catenary/config/monitor_config.h"

namespace catenary::service {

// Empty when the windows built from `running` are valid under `next`; otherwise the parts
// that differ, e.g. "the hoist (hoist file), the estimation section".
std::string window_inputs_change(const config::MonitorConfig& running, const config::MonitorConfig& next);

}  // namespace catenary::service
