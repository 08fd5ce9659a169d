#include "catenary/daemon/service_clock.h"

#include <algorithm>
#include <cmath>

namespace catenary::daemon {

ServiceClock::ServiceClock(ClockReading first, double step_threshold_s)
    : threshold_s_(step_threshold_s), service_origin_s_(first.wall_s - first.mono_s), mono_s_(first.mono_s) {}

std::optional<ClockStep> ServiceClock::observe(ClockReading r) {
  mono_s_ = std::max(mono_s_, r.mono_s);
  const double off_s = r.wall_s - to_wall_s(now_s());
  if (!(std::abs(off_s) > threshold_s_)) return std::nullopt;
  wall_offset_s_ += off_s;
  ++steps_;
  return ClockStep{off_s};
}

}  // namespace catenary::daemon
