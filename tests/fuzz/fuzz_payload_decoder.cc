// decode_payload on arbitrary bytes, and every accepted block into an ingest ChannelBuffer.
//  - The whole input is one payload: never an internal error (an exception caught inside),
//    an accepted block keeps the contract (finite values and times, dt range, sample cap).
//  - The input split at '\n' is a stream of payloads on one channel: each accepted block is
//    pushed, alternately with and without a reference time, and the buffer must stay
//    ordered and bounded whatever arrives.
//  - decode_payload (simdjson first) and the reference decoder (nlohmann-json) give the
//    same result, bit for bit, refusals and their messages included.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "catenary/ingest/channel_buffer.h"
#include "catenary/wire/detail/decode_paths.h"
#include "catenary/wire/payload_decoder.h"
#include "fuzz_check.h"

namespace {

using catenary::ingest::BufferOptions;
using catenary::ingest::ChannelBuffer;
using catenary::wire::DecodedPayload;
using catenary::wire::DecodeOptions;
using catenary::ingest::Rejection;

void check_decoded(const DecodedPayload& d, const DecodeOptions& o, std::string_view payload) {
  FUZZ_CHECK(d.reason != Rejection::kInternalError || d.ok());
  if (!d.ok()) {
    FUZZ_CHECK(!d.detail.empty());
    return;
  }
  FUZZ_CHECK(payload.size() <= o.max_payload_bytes);
  const auto& b = *d.block;
  FUZZ_CHECK(!b.values.empty());
  FUZZ_CHECK(b.values.size() <= o.max_samples);
  FUZZ_CHECK(std::isfinite(b.t0_s) && b.t0_s >= o.min_time_s && b.t0_s <= o.max_time_s);
  FUZZ_CHECK(std::isfinite(b.dt_s) && b.dt_s >= 0 && b.dt_s <= o.max_dt_s);
  FUZZ_CHECK(b.dt_s > 0 || b.values.size() == 1);
  for (const auto& v : b.values) FUZZ_CHECK(!v || std::isfinite(*v));
}

bool same(double a, double b) { return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b); }

void check_both_paths(const DecodedPayload& d, const DecodeOptions& o, std::string_view payload) {
  const DecodedPayload r = catenary::wire::detail::decode_payload_reference(payload, o);
  FUZZ_CHECK(d.ok() == r.ok());
  FUZZ_CHECK(d.reason == r.reason);
  FUZZ_CHECK(d.detail == r.detail);
  FUZZ_CHECK(d.unknown_fields == r.unknown_fields);
  if (!d.ok() || !r.ok()) return;
  FUZZ_CHECK(same(d.block->t0_s, r.block->t0_s) && same(d.block->dt_s, r.block->dt_s));
  FUZZ_CHECK(d.block->seq == r.block->seq);
  FUZZ_CHECK(d.block->values.size() == r.block->values.size());
  for (size_t i = 0; i < d.block->values.size(); ++i) {
    FUZZ_CHECK(d.block->values[i].has_value() == r.block->values[i].has_value());
    if (d.block->values[i]) FUZZ_CHECK(same(*d.block->values[i], *r.block->values[i]));
  }
}

void check_buffer(const ChannelBuffer& buffer, const BufferOptions& o) {
  const auto& s = buffer.samples();
  FUZZ_CHECK(s.size() <= o.max_samples);
  for (size_t i = 1; i < s.size(); ++i) FUZZ_CHECK(s[i - 1].t_s < s[i].t_s);
  for (const auto& x : s) FUZZ_CHECK(std::isfinite(x.t_s) && (!x.value || std::isfinite(*x.value)));
  FUZZ_CHECK(buffer.gap_events().size() <= o.max_gap_events);
  const auto& c = buffer.counters();
  FUZZ_CHECK(c.accepted_messages <= c.messages);
  FUZZ_CHECK(c.null_samples <= c.accepted_samples);
  if (!s.empty()) FUZZ_CHECK(buffer.latest_time_s() && *buffer.latest_time_s() == s.back().t_s);
  if (auto u = buffer.usual_interval_s()) FUZZ_CHECK(std::isfinite(*u));
  if (!s.empty()) FUZZ_CHECK(buffer.lower_bound(s.front().t_s) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const DecodeOptions options;

  const DecodedPayload whole = catenary::wire::decode_payload(input, options);
  check_decoded(whole, options, input);
  check_both_paths(whole, options, input);

  // The input as a stream of payloads, one per line, on one channel.
  BufferOptions buffer_options;
  buffer_options.max_samples = 4096;  // reach the cap with small inputs too
  buffer_options.max_gap_events = 64;
  ChannelBuffer buffer(buffer_options);
  size_t start = 0, index = 0;
  while (start < input.size() && index < 1000) {
    size_t end = input.find('\n', start);
    if (end == std::string_view::npos) end = input.size();
    const std::string_view line = input.substr(start, end - start);
    start = end + 1;
    const DecodedPayload d = catenary::wire::decode_payload(line, options);
    check_decoded(d, options, line);
    check_both_paths(d, options, line);
    if (!d.ok()) {
      buffer.count_rejection(d.reason);
      continue;
    }
    // Odd lines without a reference time (no clock), even lines received at the block's
    // start plus the line number in seconds (a late or early receiver).
    std::optional<double> reference;
    if (index % 2 == 0) reference = d.block->t0_s + static_cast<double>(index % 7) - 3;
    const auto outcome = buffer.push(*d.block, reference);
    if (outcome.accepted) FUZZ_CHECK(outcome.samples <= d.block->values.size());
    else FUZZ_CHECK(outcome.reason != Rejection::kInternalError);
    check_buffer(buffer, buffer_options);
    ++index;
  }
  return 0;
}
