// When the daemon may tell systemd it is alive (WATCHDOG=1): only when the MQTT network
// thread and the main loop both moved since the last ping and no prediction has been running
// for longer than a bound. A timer that pings regardless would hide a dead loop. Pure: the
// progress counters and the time are arguments.
#pragma once

#include <cstdint>

namespace catenary::daemon {

struct Progress {
  std::uint64_t network = 0;                // MqttClient::progress()
  std::uint64_t loop = 0;                   // main-loop iterations
  std::uint64_t predictions_completed = 0;  // BackgroundPredictor::completed()
  bool predictor_busy = false;
};

struct WatchdogVerdict {
  bool ping = false;
  bool network_ok = false, loop_ok = false, predictor_ok = false;
};

class WatchdogGuard {
 public:
  // A prediction busy for longer than predictor_stuck_s counts as a stuck pipeline.
  WatchdogGuard(double predictor_stuck_s, std::uint64_t network_at_start)
      : stuck_s_(predictor_stuck_s), last_network_(network_at_start) {}

  // Called at half the watchdog period.
  WatchdogVerdict check(const Progress& p, double now_s) {
    if (p.predictions_completed != last_completed_ || !p.predictor_busy) {
      last_completed_ = p.predictions_completed;
      busy_since_s_ = p.predictor_busy ? now_s : -1;
    } else if (busy_since_s_ < 0) {
      busy_since_s_ = now_s;
    }
    WatchdogVerdict v;
    v.predictor_ok = busy_since_s_ < 0 || now_s - busy_since_s_ < stuck_s_;
    v.loop_ok = p.loop != last_loop_;
    v.network_ok = p.network != last_network_;
    v.ping = v.network_ok && v.loop_ok && v.predictor_ok;
    if (v.ping) {
      last_network_ = p.network;
      last_loop_ = p.loop;
    }
    return v;
  }

 private:
  double stuck_s_;
  std::uint64_t last_network_;
  std::uint64_t last_loop_ = 0;
  std::uint64_t last_completed_ = 0;
  double busy_since_s_ = -1;
};

}  // namespace catenary::daemon
