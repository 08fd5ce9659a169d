// Why a message or block was refused, and the counters the daemon reports in its status.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace catenary::ingest {

// Every reason an input can be refused. The first group is found by the payload decoder
// (catenary::wire), the second by the topic map (catenary::wire), the third by a channel buffer.
enum class Rejection {
  // payload shape (decoder)
  kPayloadTooLarge,    // more bytes than the cap, refused before parsing
  kEmpty,              // zero bytes or only white space
  kInvalidUtf8,        // not valid UTF-8
  kTooDeep,            // brackets nested deeper than the cap (checked before parsing)
  kNotJson,            // a syntax error
  kNotObject,          // valid JSON but not an object (`7`, `[..]`, `"x"`, `null`)
  kMissingField,       // t0/t or v absent, or dt absent with more than one sample
  kWrongType,          // a field of the wrong JSON type (a number as a string, ...)
  kConflictingFields,  // both `t` and `t0`
  kNonFinite,          // NaN/Infinity as text, or a number that overflows a double
  kNoSamples,          // `v` is an empty array
  kTooManySamples,     // `v` longer than the cap
  kBadDt,              // dt <= 0 or absurdly large
  kBadTime,            // t0/t before 2000-01-01, after 2100-01-01, or the block ends there
  kBadSeq,             // seq negative or not an integer
  kInternalError,      // the decoder caught an unexpected exception (never expected)
  // routing
  kUnknownTopic,  // no channel listens on the topic
  // channel buffer
  kTooFarPast,    // the block ends too long before the reference time
  kTooFarFuture,  // the block starts too long after the reference (or latest) time
  kOutOfOrder,    // starts before the end of what is stored (overlap or older)
  kDuplicate,     // repeats the last seq of the channel
};
inline constexpr size_t kRejectionCount = 21;

// A stable kebab-case name for logs and status: "payload-too-large", "not-json", ...
const char* rejection_name(Rejection reason);

// Counts of what came in and what was refused. One per channel and one for the whole
// ingestor; plain data the daemon may copy into its status.
struct IngestCounters {
  uint64_t messages = 0;          // messages offered (known topic or not)
  uint64_t accepted_messages = 0;
  uint64_t accepted_samples = 0;  // including null samples
  uint64_t null_samples = 0;      // samples the sender marked missing
  uint64_t unknown_field_messages = 0;  // accepted, but carried keys the contract lacks
  uint64_t seq_gaps = 0;          // accepted blocks whose seq jumped forward
  uint64_t seq_missing_blocks = 0;  // sum of the jumps: blocks lost according to seq
  uint64_t seq_restarts = 0;      // accepted blocks whose seq went backwards (sender restart)
  uint64_t time_gaps = 0;         // accepted blocks starting more than 1.5 dt after the last
  uint64_t resyncs = 0;           // buffers cleared to follow a clock step (channel_buffer.h)
  std::array<uint64_t, kRejectionCount> rejected{};

  uint64_t& operator[](Rejection r) { return rejected[static_cast<size_t>(r)]; }
  uint64_t operator[](Rejection r) const { return rejected[static_cast<size_t>(r)]; }
  uint64_t total_rejected() const;
  IngestCounters& operator+=(const IngestCounters& other);
};

}  // namespace catenary::ingest
