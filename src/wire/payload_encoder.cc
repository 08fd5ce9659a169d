#include "catenary/wire/payload_encoder.h"

#include <cmath>
#include <cstdio>
#include <fmt/format.h>

namespace catenary::wire {

using ingest::SampleBlock;


std::string format_sample_value(std::optional<double> value) {
  if (!value || !std::isfinite(*value)) return "null";
  return fmt::format("{:.6f}", *value);
}

std::optional<std::string> encode_payload(const SampleBlock& block) {
  if (block.values.empty() || !std::isfinite(block.t0_s) || !std::isfinite(block.dt_s) ||
      block.dt_s < 0 || (block.dt_s == 0 && block.values.size() > 1)) {
    return std::nullopt;
  }
  const std::string t0 = fmt::format("{:.6f}", block.t0_s);
  std::string out;
  out.reserve(32 + 12 * block.values.size());
  if (block.dt_s == 0) {
    out = "{\"t\": " + t0 + ", \"v\": " + format_sample_value(block.values.front());
  } else {
    out = "{\"t0\": " + t0;
    out += ", \"dt\": " + fmt::format("{:.9g}", block.dt_s) + ", \"v\": [";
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

}  // namespace catenary::wire
