// The reconnect state machine alone (src/mqtt/connection.h): no socket, no library, the time
// passed in, so every delay is exact.
#include "connection.h"

#include <gtest/gtest.h>

namespace catenary::mqtt::detail {
namespace {

using namespace std::chrono_literals;
using Clock = Connection::Clock;

constexpr double kTol = 1e-9;  // delays are sums of a few doubles
const Clock::time_point t0{};
const BackoffOptions kNoJitter{0.5, 4.0, 0.0, 1};

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

TEST(MqttConnection, FirstAttemptIsDueAtOnce) {
  Connection c(kNoJitter, 10s, t0);
  EXPECT_EQ(c.phase(), Connection::Phase::kIdle);
  EXPECT_TRUE(c.attempt_due(t0));
}

TEST(MqttConnection, FailedAttemptsWaitTheDoublingBackoff) {
  Connection c(kNoJitter, 10s, t0);
  Clock::time_point now = t0;
  for (double expected : {0.5, 1.0, 2.0, 4.0, 4.0}) {
    ASSERT_TRUE(c.attempt_due(now));
    c.begin_attempt(now);
    const auto f = c.fail(now);
    EXPECT_FALSE(f.was_connected);
    EXPECT_NEAR(f.delay_s, expected, kTol);
    EXPECT_NEAR(seconds_between(now, c.next_attempt()), expected, kTol);
    EXPECT_FALSE(c.attempt_due(now));
    now = c.next_attempt();
  }
  EXPECT_EQ(c.attempts(), 5u);
}

TEST(MqttConnection, AttemptWithoutConnackTimesOutAfterTheConnectTimeout) {
  Connection c(kNoJitter, 2s, t0);
  c.begin_attempt(t0);
  c.attempt_handed_over(t0 + 1s);  // the library call took 1 s: the wait starts after it
  EXPECT_FALSE(c.attempt_timed_out(t0 + 3s));
  EXPECT_TRUE(c.attempt_timed_out(t0 + 3s + 1ms));
}

TEST(MqttConnection, ALostConnectionIsReportedAsSuch) {
  Connection c(kNoJitter, 10s, t0);
  c.begin_attempt(t0);
  c.connack();
  c.established();
  EXPECT_EQ(c.phase(), Connection::Phase::kConnected);
  const auto f = c.fail(t0 + 60s);
  EXPECT_TRUE(f.was_connected);
  EXPECT_EQ(c.phase(), Connection::Phase::kIdle);
}

// A CONNACK that the same loop iteration loses again still counts as a lost connection.
TEST(MqttConnection, ConnackThenErrorInTheSameIterationIsALostConnection) {
  Connection c(kNoJitter, 10s, t0);
  c.begin_attempt(t0);
  c.connack();
  EXPECT_TRUE(c.fail(t0 + 1ms).was_connected);
  c.begin_attempt(t0 + 1s);
  EXPECT_FALSE(c.fail(t0 + 2s).was_connected);
}

}  // namespace
}  // namespace catenary::mqtt::detail
