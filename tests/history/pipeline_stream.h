// Test support: the message stream of the real pipeline for a scenario, as the history will
// receive it. `catenaryd --replay` writes what the pipeline publishes ({t, topic, payload,
// retain} lines); the pipeline does not publish event/trip nor a measured transverse
// amplitude yet, so a small trip finder here makes them from the log's speed, payload and
// transverse streams (until the pipeline's own trip finder lands; then these go).
#pragma once

#include <string>
#include <vector>

#include "catenary/wire/message.h"

namespace catenary::history::testing {

struct TimedMessage {
  double t_s = 0;          // when it was published (the replay's clock)
  wire::OutMessage message;
};

// The replay output, topics made relative to `prefix`, kinds from the topic as the pipeline
// assigns them (status, alarm/..., event/alarm, event/command, estimate/..., prediction/...).
std::vector<TimedMessage> read_replay_output(const std::string& file, const std::string& prefix);

struct FoundTrip {
  double start_t_s = 0, end_t_s = 0, cruise_start_t_s = 0, cruise_end_t_s = 0;
  double cruise_speed_m_per_s = 0, accel_m_per_s2 = 0, decel_m_per_s2 = 0, distance_m = 0;
  bool descending = true;
  bool full = false;
  std::vector<double> transverse_max_mm;  // per rope; empty without a transverse stream
};

// Trips in a recorded log: runs of |speed| > 0.05 m/s; cruise where |speed| >= 99 % of the
// trip's largest; the load from the payload message before it (> 0 kg: full).
std::vector<FoundTrip> find_trips(const std::string& log_file, const std::string& prefix);

// event/trip (and estimate/transverse/catenary-<k> when measured) for each trip, published
// 1 s after its end, merged into `stream` by time.
std::vector<TimedMessage> with_trips(std::vector<TimedMessage> stream, const std::vector<FoundTrip>& trips);

}  // namespace catenary::history::testing
