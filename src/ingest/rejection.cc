#include "catenary/ingest/rejection.h"

namespace catenary::ingest {

const char* rejection_name(Rejection reason) {
  switch (reason) {
    case Rejection::kPayloadTooLarge: return "payload-too-large";
    case Rejection::kEmpty: return "empty";
    case Rejection::kInvalidUtf8: return "invalid-utf8";
    case Rejection::kTooDeep: return "too-deep";
    case Rejection::kNotJson: return "not-json";
    case Rejection::kNotObject: return "not-object";
    case Rejection::kMissingField: return "missing-field";
    case Rejection::kWrongType: return "wrong-type";
    case Rejection::kConflictingFields: return "conflicting-fields";
    case Rejection::kNonFinite: return "non-finite";
    case Rejection::kNoSamples: return "no-samples";
    case Rejection::kTooManySamples: return "too-many-samples";
    case Rejection::kBadDt: return "bad-dt";
    case Rejection::kBadTime: return "bad-time";
    case Rejection::kBadSeq: return "bad-seq";
    case Rejection::kInternalError: return "internal-error";
    case Rejection::kUnknownTopic: return "unknown-topic";
    case Rejection::kTooFarPast: return "too-far-past";
    case Rejection::kTooFarFuture: return "too-far-future";
    case Rejection::kOutOfOrder: return "out-of-order";
    case Rejection::kDuplicate: return "duplicate";
  }
  return "unknown";
}

uint64_t IngestCounters::total_rejected() const {
  uint64_t n = 0;
  for (uint64_t r : rejected) n += r;
  return n;
}

}  // namespace catenary::ingest

namespace catenary::ingest {

IngestCounters& IngestCounters::operator+=(const IngestCounters& o) {
  messages += o.messages;
  accepted_messages += o.accepted_messages;
  accepted_samples += o.accepted_samples;
  null_samples += o.null_samples;
  unknown_field_messages += o.unknown_field_messages;
  seq_gaps += o.seq_gaps;
  seq_missing_blocks += o.seq_missing_blocks;
  seq_restarts += o.seq_restarts;
  time_gaps += o.time_gaps;
  resyncs += o.resyncs;
  for (size_t i = 0; i < kRejectionCount; ++i) rejected[i] += o.rejected[i];
  return *this;
}

}  // namespace catenary::ingest
