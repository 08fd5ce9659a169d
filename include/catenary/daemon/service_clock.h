// The time the daemon runs on, and the wall clock's steps. Pure: each reading of the two
// clocks (the wall clock and a monotonic one, in seconds) comes in as an argument.
//
// Service time advances with the monotonic clock only, from the wall time of the first
// reading: delays, shelves, ticks, staleness and the watchdog measure true elapsed time, and
// an NTP step (or a manual `date -s`) neither freezes nor skips them. What the daemon shows
// the world (published times, the saved alarm states) is wall time: service time plus the
// sum of the steps detected so far (wall_offset_s()).
//
// A step is a reading whose wall clock disagrees with service time + offset by more than the
// threshold. On Linux CLOCK_MONOTONIC (std::chrono::steady_clock) is slewed with
// CLOCK_REALTIME, so an NTP slew never moves the one against the other: only a step (and a
// suspend, which stops the monotonic clock) does. The default threshold is NTP's step
// threshold: ntpd and chrony step the clock for an offset above 128 ms and slew it below, so
// every NTP step is seen, while the few microseconds between the two reads (or a preemption of
// a few ms) never are. Smaller steps add up until they pass it.
#pragma once

#include <cstdint>
#include <optional>

namespace catenary::daemon {

// ntpd's step threshold (`tinker step`, chrony's `makestep` likewise): larger offsets are
// stepped, smaller ones slewed.
inline constexpr double kClockStepThresholdS = 0.128;

struct ClockReading {
  double wall_s = 0;  // epoch s (std::chrono::system_clock)
  double mono_s = 0;  // s of a monotonic clock, any origin (std::chrono::steady_clock)
};

struct ClockStep {
  double size_s = 0;  // how far the wall clock moved against elapsed time: > 0 forward
  bool forward() const { return size_s > 0; }
};

class ServiceClock {
 public:
  explicit ServiceClock(ClockReading first, double step_threshold_s = kClockStepThresholdS);

  // Takes a reading: the step when the wall clock moved by more than the threshold against
  // the monotonic clock since the last step (reported on this reading only, once), else
  // nothing. A monotonic reading earlier than the previous one (not a monotonic clock) is
  // taken as no time elapsed.
  std::optional<ClockStep> observe(ClockReading r);

  // Service time of the latest reading, and of any monotonic reading (a message's receive
  // time), in s: epoch s at the first reading, never stepping.
  double now_s() const { return service_s(mono_s_); }
  double service_s(double mono_s) const { return mono_s + service_origin_s_; }
  // Wall time = service time + this (the sum of the steps seen).
  double wall_offset_s() const { return wall_offset_s_; }
  double to_wall_s(double service_s) const { return service_s + wall_offset_s_; }
  std::uint64_t steps() const { return steps_; }

 private:
  double threshold_s_;
  double service_origin_s_;  // service time - monotonic time
  double wall_offset_s_ = 0;
  double mono_s_;
  std::uint64_t steps_ = 0;
};

}  // namespace catenary::daemon
