#include "catenary/ingest/channel_buffer.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace catenary::ingest {

bool BufferOptions::valid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(horizon_s > 0) || !std::isfinite(horizon_s)) return fail("horizon_s: expected a finite number > 0");
  if (max_samples < 1) return fail("max_samples: expected >= 1");
  if (max_block_samples < 1) return fail("max_block_samples: expected >= 1");
  if (!(max_future_s >= 0)) return fail("max_future_s: expected >= 0");
  if (!(max_past_s >= 0)) return fail("max_past_s: expected >= 0");
  if (!(max_forward_jump_s > 0)) return fail("max_forward_jump_s: expected > 0");
  if (!(resync_after_s >= 0)) return fail("resync_after_s: expected >= 0");
  return true;
}

ChannelBuffer::ChannelBuffer(BufferOptions options) : options_(options) {}

void ChannelBuffer::count_rejection(Rejection reason) {
  ++counters_.messages;
  ++counters_[reason];
}

PushOutcome ChannelBuffer::refuse(Rejection reason) {
  count_rejection(reason);
  PushOutcome out;
  out.reason = reason;
  return out;
}

std::optional<double> ChannelBuffer::latest_time_s() const { return last_sample_t_s_; }

std::optional<Sample> ChannelBuffer::latest_value() const {
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it)
    if (it->value) return *it;
  return std::nullopt;
}

size_t ChannelBuffer::lower_bound(double t_s) const {
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t_s,
                                   [](const Sample& s, double t) { return s.t_s < t; });
  return static_cast<size_t>(it - samples_.begin());
}

std::optional<double> ChannelBuffer::sample_interval_s() const {
  return sample_dt_s_ ? sample_dt_s_ : usual_interval_s();
}

// A refused block extends the run when it starts where the previous refused one ended
// (within half an interval, no gap); otherwise it starts a new run.
bool ChannelBuffer::continues_run(double t0_s, double t_end_s, double dt_s) {
  if (options_.resync_after_s <= 0 || !(dt_s > 0)) return false;
  if (run_.active && t0_s > run_.end_s + 0.5 * dt_s && t0_s <= run_.end_s + 1.5 * dt_s) {
    run_.end_s = t_end_s;
  } else {
    run_ = {t0_s, t_end_s, true};
  }
  return run_.end_s - run_.start_s >= options_.resync_after_s;
}

PushOutcome ChannelBuffer::push(const SampleBlock& block, std::optional<double> reference_time_s) {
  // The decoder checks all of this too; the buffer does not rely on it.
  const size_t n = block.values.size();
  if (n == 0) return refuse(Rejection::kNoSamples);
  if (n > options_.max_block_samples) return refuse(Rejection::kTooManySamples);
  if (!std::isfinite(block.t0_s)) return refuse(Rejection::kBadTime);
  if (!std::isfinite(block.dt_s) || block.dt_s < 0 || (block.dt_s == 0 && n > 1))
    return refuse(Rejection::kBadDt);
  for (const auto& v : block.values)
    if (v && !std::isfinite(*v)) return refuse(Rejection::kNonFinite);
  const double t0 = block.t0_s;
  const double t_end = t0 + static_cast<double>(n - 1) * block.dt_s;
  if (!std::isfinite(t_end)) return refuse(Rejection::kBadTime);

  if (block.seq && last_seq_ && *block.seq == *last_seq_) return refuse(Rejection::kDuplicate);

  if (reference_time_s && std::isfinite(*reference_time_s)) {
    if (t0 > *reference_time_s + options_.max_future_s) return refuse(Rejection::kTooFarFuture);
    if (t_end < *reference_time_s - options_.max_past_s) return refuse(Rejection::kTooFarPast);
  }

  // The spacing that orders this block: its own dt, or the learned one for a single sample.
  const double dt = block.dt_s > 0 ? block.dt_s : sample_interval_s().value_or(0);
  bool resync = false;
  if (last_sample_t_s_) {
    const double last = *last_sample_t_s_;
    std::optional<Rejection> refusal;
    if (!(t0 > last + 0.5 * dt)) refusal = Rejection::kOutOfOrder;
    else if (t0 > last + options_.max_forward_jump_s) refusal = Rejection::kTooFarFuture;
    if (refusal) {
      if (!continues_run(t0, t_end, dt)) return refuse(*refusal);
      resync = true;
    }
  }
  run_.active = false;

  PushOutcome out;
  out.accepted = true;
  out.samples = n;
  if (resync) {
    samples_.clear();
    groups_.clear();
    evicted_ = 0;
    first_group_ = 0;
    gaps_.clear();
    intervals_s_.clear();
    usual_interval_s_.reset();
    last_seq_.reset();
    last_block_t0_s_.reset();
    last_sample_t_s_.reset();
    ++counters_.resyncs;
    out.resynced = true;
  }

  if (block.seq && last_seq_) {
    if (*block.seq > *last_seq_ && *block.seq - *last_seq_ > 1) {
      out.seq_missing = *block.seq - *last_seq_ - 1;
      ++counters_.seq_gaps;
      counters_.seq_missing_blocks += out.seq_missing;
    } else if (*block.seq < *last_seq_) {
      ++counters_.seq_restarts;
    }
  }
  if (block.seq) last_seq_ = block.seq;

  uint64_t lost_in_time = 0;
  if (last_sample_t_s_ && dt > 0 && t0 > *last_sample_t_s_ + 1.5 * dt) {
    out.time_gap_s = t0 - *last_sample_t_s_ - dt;
    const double missing = std::min(std::round((t0 - *last_sample_t_s_) / dt) - 1, 1e12);
    lost_in_time = missing >= 1 ? static_cast<uint64_t>(missing) : 1;
    ++counters_.time_gaps;
  }
  if (out.seq_missing > 0 || lost_in_time > 0) {
    GapEvent g;
    g.t_s = t0;
    g.lost_samples = lost_in_time > 0 ? lost_in_time : out.seq_missing * n;
    g.seq_jump = out.seq_missing > 0;
    g.time_gap = lost_in_time > 0;
    gaps_.push_back(g);
    while (gaps_.size() > options_.max_gap_events) gaps_.pop_front();
  }

  if (last_block_t0_s_) {
    intervals_s_.push_back(t0 - *last_block_t0_s_);
    while (intervals_s_.size() > kIntervalHistory) intervals_s_.pop_front();
    double sorted[kIntervalHistory];
    std::copy(intervals_s_.begin(), intervals_s_.end(), sorted);
    std::sort(sorted, sorted + intervals_s_.size());
    usual_interval_s_ = sorted[intervals_s_.size() / 2];
  }
  if (block.dt_s > 0) sample_dt_s_ = block.dt_s;

  for (size_t i = 0; i < n; ++i) {
    store({t0 + static_cast<double>(i) * block.dt_s, block.values[i]});
    if (!block.values[i]) ++counters_.null_samples;
  }
  last_sample_t_s_ = t_end;
  last_block_t0_s_ = t0;
  ever_received_ = true;
  ++counters_.messages;
  ++counters_.accepted_messages;
  counters_.accepted_samples += n;
  evict();
  return out;
}

void ChannelBuffer::evict() {
  const double oldest_kept = *last_sample_t_s_ - options_.horizon_s;
  while (!samples_.empty() && samples_.front().t_s < oldest_kept) pop_oldest();
  while (samples_.size() > options_.max_samples) pop_oldest();
  while (!gaps_.empty() && gaps_.front().t_s < oldest_kept) gaps_.pop_front();
}

void ChannelBuffer::store(const Sample& s) {
  const uint64_t g = (evicted_ + samples_.size()) / kSummaryGroup;
  samples_.push_back(s);
  if (groups_.empty() || g != first_group_ + groups_.size() - 1) {  // not the newest group's
    if (groups_.empty()) first_group_ = g;
    groups_.emplace_back();
  }
  Group& group = groups_.back();
  if (!s.value) {
    ++group.nulls;
    return;
  }
  const double v = *s.value;
  group.lo = group.present == 0 ? v : std::min(group.lo, v);
  group.hi = group.present == 0 ? v : std::max(group.hi, v);
  ++group.present;
}

void ChannelBuffer::pop_oldest() {
  samples_.pop_front();
  ++evicted_;
  while (!groups_.empty() && (first_group_ + 1) * kSummaryGroup <= evicted_) groups_.pop_front(), ++first_group_;
}

WindowSummary ChannelBuffer::summary(size_t first, size_t last) const {
  WindowSummary w;
  last = std::min(last, samples_.size());
  if (first >= last) return w;
  // In order, so that among equal extremes the first is kept, as one pass would.
  const auto add_value = [&](double lo, double hi, size_t present) {
    w.lo = w.present == 0 ? lo : std::min(w.lo, lo);
    w.hi = w.present == 0 ? hi : std::max(w.hi, hi);
    w.present += present;
  };
  const auto scan = [&](uint64_t from, uint64_t to) {  // global indices
    for (uint64_t g = from; g < to; ++g) {
      const Sample& s = samples_[size_t(g - evicted_)];
      if (s.value) add_value(*s.value, *s.value, 1);
      else ++w.nulls;
    }
  };
  const uint64_t a = evicted_ + first, b = evicted_ + last;
  const uint64_t full_from = (a + kSummaryGroup - 1) / kSummaryGroup, full_to = b / kSummaryGroup;
  if (full_from >= full_to) {
    scan(a, b);
    return w;
  }
  scan(a, full_from * kSummaryGroup);
  for (uint64_t g = full_from; g < full_to; ++g) {
    const Group& group = groups_[size_t(g - first_group_)];
    w.nulls += group.nulls;
    if (group.present > 0) add_value(group.lo, group.hi, group.present);
  }
  scan(full_to * kSummaryGroup, b);
  return w;
}

}  // namespace catenary::ingest
