// The reconnect state machine alone (src/mqtt/connection.h): no socket, no library, the time
// passed in, so every delay is exact.
#include "connection.h"

#include <gtest/gtest.h>

#include <array>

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

Clock::time_point at(double s) {
  return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// One attempt that the broker answers with a CONNACK at `now`.
void connect(Connection& c, Clock::time_point now) {
  c.begin_attempt(now);
  c.resolved(now);
  c.connack(now);
  c.established();
}

TEST(MqttConnection, FirstAttemptIsDueAtOnce) {
  Connection c(kNoJitter, 10s, 10s, t0);
  EXPECT_EQ(c.phase(), Connection::Phase::kIdle);
  EXPECT_TRUE(c.attempt_due(t0));
}

TEST(MqttConnection, FailedAttemptsWaitTheDoublingBackoff) {
  Connection c(kNoJitter, 10s, 10s, t0);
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
  EXPECT_EQ(c.attempts_in_outage(), 5u);
}

TEST(MqttConnection, NameLookupAndConnectEachHaveTheConnectTimeout) {
  Connection c(kNoJitter, 2s, 10s, t0);
  c.begin_attempt(t0);
  EXPECT_EQ(c.phase(), Connection::Phase::kResolving);
  EXPECT_FALSE(c.attempt_timed_out(t0 + 2s));
  EXPECT_TRUE(c.attempt_timed_out(t0 + 2s + 1ms));
  c.resolved(t0 + 1s);  // the lookup took 1 s: the CONNACK wait starts after it
  EXPECT_EQ(c.phase(), Connection::Phase::kConnecting);
  EXPECT_FALSE(c.attempt_timed_out(t0 + 3s));
  EXPECT_TRUE(c.attempt_timed_out(t0 + 3s + 1ms));
}

// A CONNACK that the same loop iteration loses again still counts as a lost connection.
TEST(MqttConnection, ConnackThenErrorInTheSameIterationIsALostConnection) {
  Connection c(kNoJitter, 10s, 10s, t0);
  c.begin_attempt(t0);
  c.resolved(t0);
  c.connack(t0);
  EXPECT_TRUE(c.fail(t0 + 1ms).was_connected);
  c.begin_attempt(t0 + 1s);
  EXPECT_FALSE(c.fail(t0 + 2s).was_connected);
}

TEST(MqttConnection, AConnectionDroppedAtOnceKeepsBackingOff) {
  Connection c(kNoJitter, 10s, 10s, t0);
  Clock::time_point now = t0;
  for (int i = 0; i < 3; ++i) {  // 0.5, 1, 2 s
    c.begin_attempt(now);
    now = now + std::chrono::duration_cast<Clock::duration>(
                    std::chrono::duration<double>(c.fail(now).delay_s));
  }
  connect(c, now);
  c.tick(now + 9s);
  const auto f = c.fail(now + 9s);  // up 9 s < stable_after 10 s
  EXPECT_TRUE(f.was_connected);
  EXPECT_NEAR(f.delay_s, 4.0, kTol) << "the fourth delay, not min_s again";
  EXPECT_TRUE(c.in_outage());
  EXPECT_EQ(c.attempts_in_outage(), 4u);
}

TEST(MqttConnection, AConnectionUpForStableAfterStartsTheBackoffAgain) {
  Connection c(kNoJitter, 10s, 10s, t0);
  c.begin_attempt(t0);
  c.fail(t0);
  connect(c, at(0.5));
  c.tick(at(10.4));
  EXPECT_TRUE(c.in_outage());
  c.tick(at(10.5));
  EXPECT_FALSE(c.in_outage());
  EXPECT_EQ(c.attempts_in_outage(), 0u);
  const auto f = c.fail(at(100));
  EXPECT_TRUE(f.was_connected);
  EXPECT_TRUE(f.first_of_outage);
  EXPECT_NEAR(f.delay_s, 0.5, kTol);
  EXPECT_EQ(c.outage_since(), at(100));
  // fail() itself sees a connection that lasted long enough, even with no tick in between.
  connect(c, at(200));
  EXPECT_NEAR(c.fail(at(211)).delay_s, 0.5, kTol);
}

// A broker that accepts every CONNECT and drops the connection at once (another client with
// the same id taking the session each time): every delay doubles up to max_s as if each
// attempt had failed, and one connection that stays up stable_after starts them from min_s.
TEST(MqttConnection, FlappingConnectionsDoubleTheDelayUntilOneStaysUp) {
  Connection c(kNoJitter, 10s, 10s, t0);
  Clock::time_point now = t0;
  for (double expected : {0.5, 1.0, 2.0, 4.0, 4.0, 4.0}) {
    ASSERT_TRUE(c.attempt_due(now));
    connect(c, now);
    c.tick(now + 50ms);
    const auto f = c.fail(now + 100ms);  // up 0.1 s
    EXPECT_TRUE(f.was_connected);
    EXPECT_NEAR(f.delay_s, expected, kTol);
    EXPECT_TRUE(c.in_outage());
    now = c.next_attempt();
  }
  EXPECT_EQ(c.attempts_in_outage(), 6u);
  connect(c, now);
  now += 10s;
  c.tick(now);  // up stable_after
  EXPECT_FALSE(c.in_outage());
  EXPECT_EQ(c.attempts_in_outage(), 0u);
  for (double expected : {0.5, 1.0, 2.0}) {  // and it flaps again: from min_s, doubling
    EXPECT_NEAR(c.fail(now).delay_s, expected, kTol);
    now = c.next_attempt();
    connect(c, now);
    now += 100ms;
  }
}

TEST(MqttConnection, StableAfterZeroStartsTheBackoffAgainAtTheConnack) {
  Connection c(kNoJitter, 10s, 0s, t0);
  for (int i = 0; i < 3; ++i) {
    c.begin_attempt(t0);
    c.fail(t0);
  }
  connect(c, t0);
  EXPECT_NEAR(c.fail(t0 + 1ms).delay_s, 0.5, kTol);
}

// Two clients with one client id: each CONNACK takes the session from the other, which is
// disconnected at that moment. With the backoff started again at every CONNACK both come
// back after min_s for ever (two takeovers per 0.5 s). With stable_after, once a delay has
// grown past stable_after the one that was up that long starts again from min_s and takes
// the session back 0.5 s later, while the other's delay stays at max_s: exactly two
// takeovers per max_s + min_s.
std::size_t takeovers(Clock::duration stable_after, double horizon_s, double from_s) {
  const BackoffOptions b{0.5, 30.0, 0.0, 1};
  std::array<Connection, 2> c{Connection(b, 10s, stable_after, t0),
                              Connection(b, 10s, stable_after, at(0.1))};
  int holder = -1;
  std::size_t n = 0;
  for (;;) {
    // The next attempt of the one that is not connected (of either, at the start).
    const int k = holder >= 0 ? 1 - holder : (c[0].next_attempt() <= c[1].next_attempt() ? 0 : 1);
    const Clock::time_point now = c[k].next_attempt();
    if (now > at(horizon_s)) return n;
    connect(c[k], now);
    if (holder >= 0) {
      c[holder].fail(now);
      if (now >= at(from_s)) ++n;
    }
    holder = k;
  }
}

TEST(MqttConnection, TwoClientsSharingAnIdSettleToTwoTakeoversPerMaxDelay) {
  const double window_s = 3000, start_s = 600;  // after the delays have grown to max_s
  const std::size_t with_reset_at_connack = takeovers(0s, start_s + window_s, start_s);
  const std::size_t with_stable = takeovers(10s, start_s + window_s, start_s);
  EXPECT_NEAR(static_cast<double>(with_reset_at_connack), window_s / 0.5, 2.0);
  EXPECT_NEAR(static_cast<double>(with_stable), 2 * window_s / 30.5, 2.0);
}

TEST(MqttConnection, OutageReportIsBoundedAndOnlyWhileNotConnected) {
  Connection c(kNoJitter, 10s, 10s, t0);
  EXPECT_FALSE(c.outage_report_due(t0 + 60s, 30s)) << "nothing failed yet";
  c.begin_attempt(t0);
  c.fail(t0);
  c.outage_reported(t0);  // the first failure is logged at once
  EXPECT_FALSE(c.outage_report_due(t0 + 29s, 30s));
  EXPECT_TRUE(c.outage_report_due(t0 + 30s, 30s));
  EXPECT_FALSE(c.outage_report_due(t0 + 31s, 30s));
  EXPECT_TRUE(c.outage_report_due(t0 + 61s, 30s));
  connect(c, t0 + 62s);
  EXPECT_FALSE(c.outage_report_due(t0 + 200s, 30s)) << "connected";
}

}  // namespace
}  // namespace catenary::mqtt::detail
