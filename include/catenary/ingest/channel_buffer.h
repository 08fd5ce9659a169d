// The recent samples of one channel in event time, with the rules that keep it ordered,
// bounded and honest about what was lost.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "catenary/ingest/rejection.h"
#include "catenary/ingest/sample_block.h"

namespace catenary::ingest {

struct BufferOptions {
  double horizon_s = 60;            // samples older than latest - horizon are dropped
  size_t max_samples = 65536;       // hard cap whatever the rate (60 s at 1 kHz fits)
  size_t max_block_samples = 20000; // a longer block is refused as kTooManySamples
  // Against the reference (receive) time r when one is given: a block starting after
  // r + max_future_s, or ending before r - max_past_s, is refused.
  double max_future_s = 5;
  double max_past_s = 60;
  // Against the channel's own latest sample time L: a block starting after
  // L + max_forward_jump_s is refused (kTooFarFuture).
  double max_forward_jump_s = 3600;
  // A run of consecutive blocks refused as out of order or too far ahead that continue
  // one another over at least resync_after_s of event time is taken for a step of the
  // sensor's clock: the buffer is cleared and restarts at the run (counted in `resyncs`).
  // 0 disables it.
  double resync_after_s = 10;
  // Gap events kept for health (pruned by horizon too).
  size_t max_gap_events = 1024;

  // True when every option is usable; otherwise false and a message naming the option.
  bool valid(std::string* error) const;
  bool operator==(const BufferOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

// Samples lost between two accepted blocks (a seq jump, a time gap or both).
struct GapEvent {
  double t_s = 0;           // start of the block after the gap
  uint64_t lost_samples = 0;  // estimated: from the time gap when dt is known, else seq
  bool seq_jump = false;
  bool time_gap = false;
};

// What the stored samples [first, last) hold, for health (ChannelBuffer::summary).
struct WindowSummary {
  size_t present = 0;  // samples with a value
  size_t nulls = 0;    // samples marked missing
  double lo = 0, hi = 0;  // least and greatest present value (0 when none): the first of equal ones
};

// What happened to one pushed block.
struct PushOutcome {
  bool accepted = false;
  Rejection reason = Rejection::kInternalError;  // meaningful only when !accepted
  size_t samples = 0;        // samples stored
  uint64_t seq_missing = 0;  // blocks missing according to seq (0: none)
  double time_gap_s = 0;     // event time lost before this block (0: contiguous)
  bool resynced = false;     // the buffer was cleared to follow a clock step
};

// The ordering rules (times in seconds of event time, dt the block's spacing, or the
// channel's learned interval for a one-sample block; L the latest stored sample time):
//  - a block whose seq equals the last accepted seq is a duplicate: dropped;
//  - a block must start at least half a sample interval after L (t0 > L + dt/2), else it
//    overlaps what is stored and is dropped as out of order. Jitter below half an interval
//    is tolerated;
//  - a block starting more than 1.5 dt after L leaves a time gap (counted, recorded);
//  - a seq above last + 1 is a seq gap (counted, recorded); a seq below last is a restart
//    of the sender's counter (counted, accepted when its times are in order).
// Memory: samples older than L - horizon_s are dropped, and never more than max_samples
// are kept (the oldest go first).
class ChannelBuffer {
 public:
  explicit ChannelBuffer(BufferOptions options = {});

  // Stores a block whose values are already in the channel's unit. reference_time_s is
  // the receive time (live: the daemon's clock; replay: the log's `t`), or nullopt when
  // there is none. Never throws on bad input: every refusal is an outcome and is counted.
  PushOutcome push(const SampleBlock& block, std::optional<double> reference_time_s);

  // The stored samples, oldest first, with strictly increasing t_s.
  const std::deque<Sample>& samples() const { return samples_; }
  size_t size() const { return samples_.size(); }
  bool ever_received() const { return ever_received_; }
  // Time of the latest stored sample (nullopt when nothing was ever stored).
  std::optional<double> latest_time_s() const;
  // The latest present value and its time.
  std::optional<Sample> latest_value() const;
  // Index of the first stored sample with t_s >= t (size() when none).
  size_t lower_bound(double t_s) const;
  // The usual spacing between the starts of consecutive accepted blocks (the message
  // interval in event time): the median of the last few, nullopt before the second block.
  std::optional<double> usual_interval_s() const { return usual_interval_s_; }
  // The sample spacing of the latest block with more than one sample (or the usual
  // interval for single-sample streams); nullopt while unknown.
  std::optional<double> sample_interval_s() const;
  const std::deque<GapEvent>& gap_events() const { return gaps_; }
  // The counts and extremes of the stored samples [first, last) (indices into samples()),
  // the same as one pass over them, from per-group summaries of kSummaryGroup samples:
  // O(last - first) / kSummaryGroup + 2 kSummaryGroup, so health costs little per evaluation.
  WindowSummary summary(size_t first, size_t last) const;
  static constexpr size_t kSummaryGroup = 32;
  const IngestCounters& counters() const { return counters_; }
  const BufferOptions& options() const { return options_; }

  // Counts a refusal found before the buffer (decoder) against this channel.
  void count_rejection(Rejection reason);
  void count_unknown_fields() { ++counters_.unknown_field_messages; }

 private:
  PushOutcome refuse(Rejection reason);
  bool continues_run(double t0_s, double t_end_s, double dt_s);
  void evict();
  void store(const Sample& s);
  void pop_oldest();

  BufferOptions options_;
  std::deque<Sample> samples_;
  std::deque<GapEvent> gaps_;
  IngestCounters counters_;
  bool ever_received_ = false;
  std::optional<uint64_t> last_seq_;
  std::optional<double> last_block_t0_s_;
  std::optional<double> last_sample_t_s_;  // survives eviction of all samples
  std::optional<double> sample_dt_s_;
  static constexpr size_t kIntervalHistory = 15;
  std::deque<double> intervals_s_;
  std::optional<double> usual_interval_s_;  // the median of intervals_s_, kept as they change
  // Summaries of the samples by global index g (samples_[i] is g = evicted_ + i), one per
  // kSummaryGroup consecutive g; groups_.front() is group first_group_. The oldest may
  // count samples already evicted: summary() reads only groups wholly inside its range.
  struct Group {
    double lo = 0, hi = 0;
    uint32_t present = 0, nulls = 0;
  };
  std::deque<Group> groups_;
  uint64_t evicted_ = 0;
  uint64_t first_group_ = 0;
  // The run of refused blocks that may be a clock step.
  struct Run {
    double start_s = 0, end_s = 0;
    bool active = false;
  } run_;
};

}  // namespace catenary::ingest
