// The watchdog's view of the network thread (src/mqtt/progress.h), with the time passed in.
#include "progress.h"

#include <gtest/gtest.h>

namespace catenary::mqtt::detail {
namespace {

using namespace std::chrono_literals;
using Clock = Progress::Clock;
const Clock::time_point t0{};

TEST(MqttProgress, EachIterationCounts) {
  Progress p(t0);
  p.bump(t0 + 1s);
  p.bump(t0 + 2s);
  EXPECT_EQ(p.value(t0 + 3s), 2u);
  EXPECT_EQ(p.last(t0 + 3s), t0 + 2s);
}

// Inside a call bounded by 1 s the value moves one step per 100 ms for 1 s, then stops: a
// call that overruns its bound looks like a hung thread.
TEST(MqttProgress, ABoundedCallMovesWithTheClockUpToItsBound) {
  Progress p(t0);
  p.bump(t0);
  p.enter_bounded_call(t0, 1s);
  EXPECT_EQ(p.value(t0 + 50ms), 1u);
  EXPECT_EQ(p.value(t0 + 350ms), 4u);
  EXPECT_EQ(p.value(t0 + 1s), 11u);
  EXPECT_EQ(p.value(t0 + 5s), 11u);
  EXPECT_EQ(p.last(t0 + 5s), t0 + 1s);
}

TEST(MqttProgress, LeavingACallNeverTakesTheValueBack) {
  Progress p(t0);
  p.enter_bounded_call(t0, 10s);
  EXPECT_EQ(p.value(t0 + 450ms), 4u);
  // The thread took its time before a reader that asked later: still at least 4.
  p.leave_bounded_call(t0 + 420ms);
  EXPECT_EQ(p.value(t0 + 460ms), 4u);
  p.bump(t0 + 500ms);
  EXPECT_EQ(p.value(t0 + 600ms), 5u) << "no more clock steps once out of the call";
}

}  // namespace
}  // namespace catenary::mqtt::detail
