#include "catenary/ingest/payload_encoder.h"

#include <cmath>
#include <cstdio>

namespace catenary::ingest {

std::string format_sample_value(std::optional<double> value) {
  if (!value || !std::isfinite(*value)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", *value);
  return buf;
}

std::optional<std::string> encode_payload(const SampleBlock& block) {
  if (block.values.empty() || !std::isfinite(block.t0_s) || !std::isfinite(block.dt_s) ||
      block.dt_s < 0 || (block.dt_s == 0 && block.values.size() > 1)) {
    return std::nullopt;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", block.t0_s);
  std::string out;
  out.reserve(32 + 12 * block.values.size());
  if (block.dt_s == 0) {
    out = std::string("{\"t\": ") + buf + ", \"v\": " + format_sample_value(block.values.front());
  } else {
    out = std::string("{\"t0\": ") + buf;
    std::snprintf(buf, sizeof buf, "%.9g", block.dt_s);
    out += std::string(", \"dt\": ") + buf + ", \"v\": [";
    for (size_t i = 0; i < block.values.size(); ++i) {
      if (i) out += ", ";
      out += format_sample_value(block.values[i]);
    }
    out += "]";
  }
  if (block.seq) out += ", \"seq\": " + std::to_string(*block.seq);
  out += "}";
  return out;
}

}  // namespace catenary::ingest
