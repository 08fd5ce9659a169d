// The reconnect state machine of the network thread: phases, attempt deadlines and the
// backoff, with no socket, no library and no clock (the time comes in as an argument), so that
// its sequence of attempts can be tested alone (internal to catenary_mqtt).
#pragma once

#include <chrono>
#include <cstdint>

#include "catenary/mqtt/backoff.h"

namespace catenary::mqtt::detail {

//     kIdle --(next_attempt reached: begin_attempt)--> kConnecting --(established)--> kConnected
//       ^                                                  |                            |
//       +------------------------- fail() -----------------+----------------------------+
// One owner thread; not thread-safe.
class Connection {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Phase { kIdle, kConnecting, kConnected };

  // What fail() decided.
  struct Failure {
    bool was_connected = false;  // an established connection (or a CONNACK) was lost
    double delay_s = 0;          // until the next attempt
  };

  // The first attempt is due at `now`.
  Connection(const BackoffOptions& backoff, std::chrono::seconds connect_timeout,
             Clock::time_point now);

  Phase phase() const { return phase_; }
  // kIdle and the backoff has elapsed.
  bool attempt_due(Clock::time_point now) const {
    return phase_ == Phase::kIdle && now >= next_attempt_;
  }
  Clock::time_point next_attempt() const { return next_attempt_; }

  // kIdle -> kConnecting: an attempt starts at `now` (fail() if the library refuses it).
  void begin_attempt(Clock::time_point now);
  // The library call of the attempt returned at `now`: the CONNACK wait starts.
  void attempt_handed_over(Clock::time_point now) { attempt_started_ = now; }
  // The library reported a successful CONNACK for the current attempt.
  void connack() { connack_seen_ = true; }
  // kConnecting -> kConnected, once the loop iteration that carried the CONNACK succeeded:
  // the next failure waits backoff.min_s again.
  void established();
  // kConnecting for longer than connect_timeout since attempt_handed_over().
  bool attempt_timed_out(Clock::time_point now) const;
  // Any phase -> kIdle: the attempt or the connection failed at `now`; schedules the next
  // attempt after the backoff's next delay.
  Failure fail(Clock::time_point now);

  std::uint64_t attempts() const { return attempts_; }

 private:
  Backoff backoff_;
  Clock::duration connect_timeout_;
  Phase phase_ = Phase::kIdle;
  Clock::time_point next_attempt_;
  Clock::time_point attempt_started_{};
  bool connack_seen_ = false;  // during the current attempt
  std::uint64_t attempts_ = 0;
};

}  // namespace catenary::mqtt::detail
