#include "connection.h"

namespace catenary::mqtt::detail {

Connection::Connection(const BackoffOptions& backoff, std::chrono::seconds connect_timeout,
                       Clock::time_point now)
    : backoff_(backoff), connect_timeout_(connect_timeout), next_attempt_(now) {}

void Connection::begin_attempt(Clock::time_point now) {
  phase_ = Phase::kConnecting;
  attempt_started_ = now;
  connack_seen_ = false;
  ++attempts_;
}

void Connection::established() {
  phase_ = Phase::kConnected;
  backoff_.reset();
}

bool Connection::attempt_timed_out(Clock::time_point now) const {
  return phase_ == Phase::kConnecting && now - attempt_started_ > connect_timeout_;
}

Connection::Failure Connection::fail(Clock::time_point now) {
  Failure f;
  f.was_connected = phase_ == Phase::kConnected || connack_seen_;
  connack_seen_ = false;
  phase_ = Phase::kIdle;
  f.delay_s = backoff_.next_s();
  next_attempt_ = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(f.delay_s));
  return f;
}

}  // namespace catenary::mqtt::detail
