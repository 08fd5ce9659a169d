// Reconnect delays: capped exponential (doubling) with optional, seeded jitter. Pure: no
// clock, no I/O, so the sequence of delays is reproducible in tests.
#pragma once

#include <cstdint>

namespace catenary::mqtt {

struct BackoffOptions {
  double min_s = 0.5;    // first delay after a failure, > 0
  double max_s = 30.0;   // cap, >= min_s
  double jitter = 0.2;   // in [0, 1): each delay is shortened by up to this share
  std::uint64_t seed = 0;  // jitter seed; 0 = derived from the client id (see MqttClient)
};

// delay_n = min(max_s, min_s * 2^n) * (1 - jitter * u_n), u_n in [0, 1) from a seeded
// generator, n = failures since the last reset(). Not thread-safe (one owner thread).
class Backoff {
 public:
  explicit Backoff(const BackoffOptions& options);
  // The delay before the next attempt, in seconds; advances n.
  double next_s();
  // After a successful connection: the next failure waits min_s (before jitter) again.
  void reset() { failures_ = 0; }
  int failures() const { return failures_; }

 private:
  BackoffOptions options_;
  std::uint64_t state_;
  int failures_ = 0;
};

}  // namespace catenary::mqtt
