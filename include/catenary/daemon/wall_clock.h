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

// Both clocks now: the daemon's production clock source (service_clock.h). A preemption
// between two reads would look like a step of the wall clock (tens of ms on a loaded
// machine): the wall clock is read between two monotonic reads, and of a few tries the one
// whose monotonic reads are closest is kept, with their middle.
inline ClockReading read_system_clocks() {
  constexpr int kTries = 4;
  constexpr double kCloseS = 1e-4;  // a read without preemption takes well under a microsecond
  ClockReading best;
  double best_gap_s = 0;
  for (int i = 0; i < kTries; ++i) {
    const double before_s = mono_s(std::chrono::steady_clock::now());
    const double w = wall_s();
    const double after_s = mono_s(std::chrono::steady_clock::now());
    if (i == 0 || after_s - before_s < best_gap_s) {
      best = {w, 0.5 * (before_s + after_s)};
      best_gap_s = after_s - before_s;
    }
    if (best_gap_s < kCloseS) break;
  }
  return best;
}

}  // namespace catenary::daemon
