// Samples as they come from one message and as a channel keeps them.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace catenary::ingest {

// One block of equally spaced samples from one message, in event time (the sensor's
// clock, epoch seconds). Sample i is at t0_s + i dt_s; an empty optional is a sample the
// sensor marked missing (`null`), which stays a gap and never becomes a value.
// dt_s may be 0 only for a block of one sample (the `{"t": .., "v": ..}` form).
struct SampleBlock {
  double t0_s = 0;
  double dt_s = 0;
  std::vector<std::optional<double>> values;
  std::optional<uint64_t> seq;  // per-topic counter when the sender gives one
};

// One stored sample: event time and value in the channel's unit (none when missing).
struct Sample {
  double t_s = 0;
  std::optional<double> value;
};

}  // namespace catenary::ingest
