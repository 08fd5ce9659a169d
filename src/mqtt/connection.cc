#include "connection.h"

namespace catenary::mqtt::detail {

Connection::Connection(const BackoffOptions& backoff, Clock::duration connect_timeout,
                       Clock::duration stable_after, Clock::time_point now)
    : backoff_(backoff),
      connect_timeout_(connect_timeout),
      stable_after_(stable_after),
      next_attempt_(now),
      outage_since_(now) {}

void Connection::begin_attempt(Clock::time_point now) {
  phase_ = Phase::kResolving;
  stage_started_ = now;
  connack_seen_ = false;
  ++attempts_;
  ++attempts_in_outage_;
}

void Connection::resolved(Clock::time_point now) {
  phase_ = Phase::kConnecting;
  stage_started_ = now;
}

void Connection::connack(Clock::time_point now) {
  connack_seen_ = true;
  connected_at_ = now;
}

void Connection::established() { phase_ = Phase::kConnected; }

bool Connection::attempt_timed_out(Clock::time_point now) const {
  return (phase_ == Phase::kResolving || phase_ == Phase::kConnecting) &&
         now - stage_started_ > connect_timeout_;
}

void Connection::tick(Clock::time_point now) {
  if (phase_ != Phase::kConnected || stable_ || now - connected_at_ < stable_after_) return;
  stable_ = true;
  backoff_.reset();
  attempts_in_outage_ = 0;
  failures_in_outage_ = 0;
}

Connection::Failure Connection::fail(Clock::time_point now) {
  tick(now);  // a connection that lasted long enough was stable, even if no tick saw it
  Failure f;
  f.was_connected = phase_ == Phase::kConnected || connack_seen_;
  if (stable_) {
    stable_ = false;
    outage_since_ = now;
  }
  f.first_of_outage = ++failures_in_outage_ == 1;
  connack_seen_ = false;
  phase_ = Phase::kIdle;
  f.delay_s = backoff_.next_s();
  next_attempt_ = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(f.delay_s));
  return f;
}

bool Connection::outage_report_due(Clock::time_point now, Clock::duration interval) {
  if (stable_ || phase_ == Phase::kConnected || failures_in_outage_ == 0 ||
      now - last_report_ < interval)
    return false;
  last_report_ = now;
  return true;
}

}  // namespace catenary::mqtt::detail
