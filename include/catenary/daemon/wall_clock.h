// The wall clock as the daemon's adapters read it: epoch seconds. The pipeline never reads a
// clock (times come in as arguments); the daemon and its outputs take them from here.
#pragma once

#include <chrono>

namespace catenary::daemon {

// A time point of the system clock in epoch seconds.
inline double epoch_s(std::chrono::system_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

// Now, in epoch seconds.
inline double wall_s() { return epoch_s(std::chrono::system_clock::now()); }

}  // namespace catenary::daemon
