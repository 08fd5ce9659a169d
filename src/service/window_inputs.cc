#include "catenary/service/window_inputs.h"

namespace catenary::service {

std::string window_inputs_change(const config::MonitorConfig& a, const config::MonitorConfig& b) {
  std::string why;
  auto differs = [&](bool same, const char* what) {
    if (!same) why += (why.empty() ? "" : ", ") + std::string(what);
  };
  differs(a.hoist == b.hoist, "the hoist (hoist file)");
  // The prefix is part of the channel map: another prefix is other streams.
  differs(a.topic_prefix == b.topic_prefix && a.topics == b.topics, "the channel topics (topic_prefix, inputs)");
  differs(a.buffers == b.buffers, "the ingest buffers");
  differs(a.health == b.health, "the sensor health limits");
  differs(a.decode == b.decode, "the payload limits");
  differs(a.estimation == b.estimation, "the estimation section (cylinders included)");
  differs(a.event_clock == b.event_clock, "the clock");
  return why;
}

}  // namespace catenary::service
