// The daemon in this process with an injected clock: a step of +1 h and of -1 h while it
// runs is logged once, and the alarm states it saves carry the new wall clock. No broker is
// needed: the daemon starts without one and keeps trying (docs/daemon.md, "systemd").
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <thread>

#include "catenary/alarm/state_store.h"
#include "catenary/daemon/daemon.h"
#include "mosquitto_broker.h"
#include "paper_daemon_config.h"
#include "temp_dir.h"
#include "text_file.h"

namespace catenary::daemon {
namespace {

using namespace std::chrono_literals;

constexpr double kT0 = 1765650000.0;

// A clock the test moves: both readings advance together; step() moves the wall one alone.
class TestClock {
 public:
  ClockReading read() {
    std::lock_guard lock(mu_);
    return r_;
  }
  void run(double dt_s) {
    std::lock_guard lock(mu_);
    r_.wall_s += dt_s;
    r_.mono_s += dt_s;
  }
  void step(double size_s) {
    std::lock_guard lock(mu_);
    r_.wall_s += size_s;
  }

 private:
  std::mutex mu_;
  ClockReading r_{kT0, 100};
};

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(DaemonClock, AStepIsLoggedOnceAndTheSavedStatesFollowTheNewWallClock) {
  for (const double step : {3600.0, -3600.0}) {
    SCOPED_TRACE(step);
    test::TempDir dir("catenary-clock");
    const int port = test::pick_free_port();  // nothing listens there
    auto config = test::paper_daemon_config(port, "test/clock", dir.file("state"), "catenaryd-clock-test");
    ASSERT_TRUE(test::write_text(dir.file("catenaryd.json"), config.dump()));

    TestClock clock;
    std::string error;
    int code = 0;
    testing::internal::CaptureStderr();
    auto d = Daemon::create(dir.file("catenaryd.json"), &error, &code, [&] { return clock.read(); });
    ASSERT_TRUE(d) << error;
    std::thread loop([&] { (void)d->run(); });
    // 4 s of the injected clock in 10 ms strides (real time a little more): the sensor alarms
    // (no data, startup grace 1 s) are raised and saved; then the step, then 3 s more.
    for (int i = 0; i < 400; ++i) {
      clock.run(0.01);
      std::this_thread::sleep_for(10ms);
    }
    clock.step(step);
    for (int i = 0; i < 300; ++i) {
      clock.run(0.01);
      std::this_thread::sleep_for(10ms);
    }
    // Saved at the step already (atomic replace: the file can be read while the daemon runs),
    // not only at the stop: a crash after a step leaves no times of the old clock behind.
    {
      alarm::StateStore running(dir.file("state"));
      const auto now_saved = running.load();
      ASSERT_EQ(now_saved.status, alarm::StateStore::LoadStatus::kLoaded) << now_saved.message;
      for (const auto& r : now_saved.snapshot.alarms) {
        if (!r.tracker.last_t_s) continue;
        EXPECT_GT(*r.tracker.last_t_s - step, kT0 + 4 - 1.0) << r.state.id.text();
        EXPECT_LT(std::abs(*r.tracker.last_t_s - clock.read().wall_s), 3.0 + 1.0) << r.state.id.text();
      }
    }
    // The last ticks: slower than real time, so that a loaded machine's loop still ticks at
    // each (it waits at most 50 ms for a message between iterations).
    for (int i = 0; i < 5; ++i) {
      clock.run(0.1);
      std::this_thread::sleep_for(200ms);
    }
    const double wall_at_stop = clock.read().wall_s;
    d->request_stop();
    loop.join();
    const std::string log = testing::internal::GetCapturedStderr();

    EXPECT_EQ(d->counters().clock_steps, 1u);
    EXPECT_EQ(count(log, "the wall clock stepped"), 1u) << log.substr(0, 4000);
    EXPECT_EQ(count(log, step > 0 ? "stepped forward by 3600.000 s" : "stepped backward by 3600.000 s"), 1u);

    // Saved at the stop: every alarm's latest time is the wall clock of the last ticks (the
    // publish interval is 0.2 s; 1 s leaves room for a late loop iteration).
    alarm::StateStore store(dir.file("state"));
    const auto saved = store.load();
    ASSERT_EQ(saved.status, alarm::StateStore::LoadStatus::kLoaded) << saved.message;
    int with_time = 0;
    for (const auto& r : saved.snapshot.alarms) {
      if (!r.tracker.last_t_s) continue;
      ++with_time;
      EXPECT_NEAR(*r.tracker.last_t_s, wall_at_stop, 1.0) << r.state.id.text();
      // Raised after the grace (1 s) and before the step (at 4 s), shown moved by the step.
      if (r.state.since_s) {
        EXPECT_GE(*r.state.since_s - step, kT0 + 1 - 1e-3) << r.state.id.text();
        EXPECT_LE(*r.state.since_s - step, kT0 + 4) << r.state.id.text();
      }
    }
    EXPECT_GT(with_time, 0);
  }
}

}  // namespace
}  // namespace catenary::daemon
