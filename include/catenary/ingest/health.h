// Sensor health of one channel at a given event time: never received, stale, gapped,
// stuck, out of range. Pure: the time of evaluation is an argument.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "catenary/ingest/channel.h"
#include "catenary/ingest/channel_buffer.h"

namespace catenary::ingest {

// The health rules of one channel kind. Times in seconds of event time.
struct KindHealthOptions {
  // Stale: at time t, age = t - (latest sample time). Stale when
  //   age > max(stale_factor * usual interval, min_stale_s)
  // with the usual interval learned from the stream (ChannelBuffer::usual_interval_s: the
  // median spacing of recent block starts); before it is known (one block) the threshold
  // is min_stale_s. Example: a 10 Hz stream ending at t = 5 s with factor 5 and floor
  // 0.5 s is stale after 5.5 s (fine at 5.2 s, stale at 6 s).
  bool stale_check = true;
  double stale_factor = 5;
  double min_stale_s = 0.5;
  // Gapped: over the gap_window_s ending at the latest sample, the share of samples
  // missing (nulls plus those lost in time gaps and seq jumps) exceeds max_missing_share.
  double gap_window_s = 10;
  double max_missing_share = 0.05;
  // Stuck: over the stuck_window_s ending at the latest sample, at least stuck_min_samples
  // present values, the stored samples cover the window, and max - min <= stuck_tolerance.
  // On for the kinds whose signal always carries noise (deflection, pressure, transverse);
  // off for speed, position and payload, which are legitimately constant at rest.
  bool stuck_check = true;
  double stuck_window_s = 2;
  double stuck_tolerance = 1e-9;  // in the channel's unit
  size_t stuck_min_samples = 10;
  // Out of range: a present value in the range_window_s ending at the latest sample lies
  // outside [min_value, max_value] (the channel's unit).
  double min_value = -1e308;
  double max_value = 1e308;
  double range_window_s = 1;
  bool operator==(const KindHealthOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

struct HealthOptions {
  std::array<KindHealthOptions, kChannelKindCount> kinds;
  // Defaults: deflection |mm| <= 50, pressure 0..40 MPa, speed |m/s| <= 25, position
  // -50..5000 m, payload 0..100000 kg, transverse |mm| <= 1000; payload not checked for
  // staleness (it comes once per trip).
  static HealthOptions defaults();
  KindHealthOptions& of(ChannelKind kind) { return kinds[kind_slot(kind)]; }
  const KindHealthOptions& of(ChannelKind kind) const { return kinds[kind_slot(kind)]; }
  bool valid(std::string* error) const;
  bool operator==(const HealthOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

enum class HealthProblemKind { kNeverReceived, kStale, kGapped, kStuck, kOutOfRange };

// One problem, with the numbers an alarm message carries. `message` is ready for a
// `sensor` alarm: "sheave-4-deflection: no samples for 3.2 s (usual interval 0.1 s)".
struct HealthProblem {
  HealthProblemKind kind = HealthProblemKind::kStale;
  std::string message;
  double value = 0;  // stale: age s; gapped: missing share; stuck: window s; range: value
  double limit = 0;  // the threshold it crossed, same unit
  const char* unit = "";
};

struct ChannelHealth {
  ChannelId channel;
  std::string name;
  // False when there is any problem: estimators do not use the channel's recent samples.
  bool valid = false;
  std::vector<HealthProblem> problems;
  bool has(HealthProblemKind kind) const;
};

// Health of `buffer` (channel `channel`) at event time t_s.
ChannelHealth evaluate_health(const ChannelBuffer& buffer, ChannelId channel,
                              const KindHealthOptions& options, double t_s);

}  // namespace catenary::ingest
