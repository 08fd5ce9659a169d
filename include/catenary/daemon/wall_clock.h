// The clocks as the daemon's adapters read them: epoch seconds of the wall clock, seconds of
// the monotonic one. The pipeline never reads a clock (times come in as arguments); the
// daemon and its outputs take them from here.
#pragma once

#include <chrono>

#include "catenary/daemon/service_clock.h"

namespace catenary::daemon {

// A time point of the system clock in epoch seconds.
inline double epoch_s(std::chrono::system_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

// Now, in epoch seconds.
inline double wall_s() { return epoch_s(std::chrono::system_clock::now()); }

// A time point of the monotonic clock in seconds (of its own origin).
inline double mono_s(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

// Both clocks now: the daemon's production clock source (service_clock.h).
inline ClockReading read_system_clocks() {
  return {wall_s(), mono_s(std::chrono::steady_clock::now())};
}

}  // namespace catenary::daemon
