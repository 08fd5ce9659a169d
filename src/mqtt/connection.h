// The reconnect state machine of the network thread: phases, attempt deadlines, the backoff
// and the outage it is in, with no socket, no library and no clock (the time comes in as an
// argument), so that its sequence of attempts can be tested alone (internal to catenary_mqtt).
#pragma once

#include <chrono>
#include <cstdint>

#include "catenary/mqtt/backoff.h"

namespace catenary::mqtt::detail {

//   kIdle --(attempt due: begin_attempt)--> kResolving --(resolved)--> kConnecting
//     ^                                         |                          |
//     |                                         |                 (CONNACK: established)
//     |                                         |                          v
//     +-------------------- fail() -------------+---------------------- kConnected
//
// The backoff starts again from min_s only once a connection has stayed up for
// `stable_after` (tick()), not at its CONNACK: a connection that the broker drops at once -
// two clients with one client id taking the session from each other, an ACL or quota that
// disconnects - is backed off like a failed attempt instead of being retried every min_s.
// An outage lasts from the first failure after a stable connection (or from the start) to the
// next stable connection. One owner thread; not thread-safe.
class Connection {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Phase { kIdle, kResolving, kConnecting, kConnected };

  // What fail() decided.
  struct Failure {
    bool was_connected = false;  // an established connection (or a CONNACK) was lost
    bool first_of_outage = false;  // the outage began with this failure
    double delay_s = 0;          // until the next attempt
  };

  // The first attempt is due at `now`; `stable_after` zero: the backoff restarts at the
  // CONNACK.
  Connection(const BackoffOptions& backoff, Clock::duration connect_timeout,
             Clock::duration stable_after, Clock::time_point now);

  Phase phase() const { return phase_; }
  // kIdle and the backoff has elapsed.
  bool attempt_due(Clock::time_point now) const {
    return phase_ == Phase::kIdle && now >= next_attempt_;
  }
  Clock::time_point next_attempt() const { return next_attempt_; }

  // kIdle -> kResolving: an attempt starts at `now` (its name is looked up first).
  void begin_attempt(Clock::time_point now);
  // kResolving -> kConnecting: the address is known and the connect was handed to the
  // library at `now`; the wait for the CONNACK starts.
  void resolved(Clock::time_point now);
  // The library reported a successful CONNACK for the current attempt at `now`.
  void connack(Clock::time_point now);
  // kConnecting -> kConnected, once the loop iteration that carried the CONNACK succeeded.
  void established();
  // kResolving or kConnecting for longer than connect_timeout (each stage has its own).
  bool attempt_timed_out(Clock::time_point now) const;
  // Marks the connection stable once it has been up for stable_after: the backoff restarts
  // from min_s and the outage is over. Call it every iteration.
  void tick(Clock::time_point now);
  // Any phase -> kIdle: the attempt or the connection failed at `now`; schedules the next
  // attempt after the backoff's next delay.
  Failure fail(Clock::time_point now);

  std::uint64_t attempts() const { return attempts_; }
  // Attempts since the connection was last stable (or since the start); 0 while it is.
  std::uint64_t attempts_in_outage() const { return attempts_in_outage_; }
  bool in_outage() const { return !stable_; }
  Clock::time_point outage_since() const { return outage_since_; }

  // The rate bound of the outage log: true when not connected, at least one attempt of this
  // outage failed and nothing was reported for `interval`; then counts as reported.
  bool outage_report_due(Clock::time_point now, Clock::duration interval);
  // Something about the outage was logged at `now` (the first failure is, at once).
  void outage_reported(Clock::time_point now) { last_report_ = now; }

 private:
  Backoff backoff_;
  Clock::duration connect_timeout_;
  Clock::duration stable_after_;
  Phase phase_ = Phase::kIdle;
  Clock::time_point next_attempt_;
  Clock::time_point stage_started_{};
  Clock::time_point connected_at_{};
  bool connack_seen_ = false;  // during the current attempt
  bool stable_ = false;
  std::uint64_t attempts_ = 0;
  std::uint64_t attempts_in_outage_ = 0;
  std::uint64_t failures_in_outage_ = 0;
  Clock::time_point outage_since_;
  Clock::time_point last_report_{};
};

}  // namespace catenary::mqtt::detail
