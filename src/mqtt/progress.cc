#include "progress.h"

#include <algorithm>

namespace catenary::mqtt::detail {

void Progress::bump(Clock::time_point now) {
  std::lock_guard lock(mu_);
  ++count_;
  last_ = now;
}

void Progress::enter_bounded_call(Clock::time_point now, Clock::duration bound) {
  std::lock_guard lock(mu_);
  call_start_ = now;
  call_bound_ = bound;
}

void Progress::leave_bounded_call(Clock::time_point now) {
  std::lock_guard lock(mu_);
  if (!call_start_) return;
  // A reader may have taken a later time than this thread before the lock: count at least
  // what it was shown, so the value never goes back.
  const std::uint64_t steps = call_steps(std::max(now, seen_));
  if (steps > 0) last_ = *call_start_ + static_cast<Clock::rep>(steps) * kStep;
  count_ += steps;
  call_start_.reset();
}

std::uint64_t Progress::call_steps(Clock::time_point now) const {
  if (!call_start_ || now <= *call_start_) return 0;
  const Clock::duration inside = std::min(now - *call_start_, call_bound_);
  return static_cast<std::uint64_t>(inside / kStep);
}

std::uint64_t Progress::value(Clock::time_point now) const {
  std::lock_guard lock(mu_);
  seen_ = std::max(seen_, now);
  return count_ + call_steps(now);
}

Progress::Clock::time_point Progress::last(Clock::time_point now) const {
  std::lock_guard lock(mu_);
  seen_ = std::max(seen_, now);
  const std::uint64_t steps = call_steps(now);
  return steps > 0 ? std::max(last_, *call_start_ + static_cast<Clock::rep>(steps) * kStep) : last_;
}

}  // namespace catenary::mqtt::detail
