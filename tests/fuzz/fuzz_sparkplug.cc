// Sparkplug B payloads from the network: decode_payload on arbitrary bytes, and the same
// bytes as every kind of message the gateway input and the edge node receive.
//  - decode never fails without a message; what it accepts encodes again and decodes to
//    the same metrics (values, names, aliases, types);
//  - the gateway input, fed the bytes as each of its topics (after births), gives blocks
//    with finite times and spacing and values that are finite or missing;
//  - the edge node, fed them as NCMD, DCMD and STATE, never publishes anything but births
//    or an NDEATH and gives commands only in the native form.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "catenary/sparkplug/edge_node.h"
#include "catenary/sparkplug/gateway_input.h"
#include "catenary/sparkplug/payload.h"
#include "fuzz_check.h"

namespace {

using namespace catenary::sparkplug;

void check_decode(std::string_view input) {
  std::string error;
  const auto p = decode_payload(input, &error);
  if (!p) {
    FUZZ_CHECK(!error.empty());
    return;
  }
  // Accepted: it encodes (every value fits its type) and reads back the same, except the
  // metrics without datatype, whose wire value has no type to encode it with.
  Payload typed = *p;
  std::erase_if(typed.metrics, [](const Metric& m) {
    return m.datatype == DataType::kUnknown || m.datatype == DataType::kDataSet || m.datatype == DataType::kTemplate ||
           std::holds_alternative<Opaque>(m.value);
  });
  for (Metric& m : typed.metrics) std::erase_if(m.properties, [](const Property& x) { return std::holds_alternative<Opaque>(x.value); });
  const std::string bytes = encode_payload(typed, &error);
  FUZZ_CHECK(error.empty());
  const auto back = decode_payload(bytes, &error);
  FUZZ_CHECK(back && back->metrics.size() == typed.metrics.size());
  for (size_t i = 0; i < typed.metrics.size(); ++i) {
    const Metric& a = typed.metrics[i];
    const Metric& b = back->metrics[i];
    FUZZ_CHECK(a.name == b.name && a.alias == b.alias && a.datatype == b.datatype && a.properties.size() == b.properties.size());
    // NaN != NaN: compare the encodings instead of the values.
    Payload one, other;
    one.metrics = {a};
    other.metrics = {b};
    FUZZ_CHECK(encode_payload(one) == encode_payload(other));
  }
}

void check_gateway(std::string_view input) {
  GatewayInputOptions o;
  o.channels = {{{catenary::ingest::ChannelKind::kSheaveDeflection, 1}, {"g", "e", "d", "m"}, 0.01, 0},
                {{catenary::ingest::ChannelKind::kWinderSpeed, 0}, {"g", "e", "", "s"}, 1, 0}};
  GatewayInput in(o);
  for (const char* topic : {"spBv1.0/g/NBIRTH/e", "spBv1.0/g/DBIRTH/e/d", "spBv1.0/g/NDATA/e", "spBv1.0/g/DDATA/e/d",
                            "spBv1.0/g/DDEATH/e/d", "spBv1.0/g/NDEATH/e"}) {
    const GatewayOutput out = in.on_message(topic, input, 1765650000.0);
    for (const ChannelBlock& b : out.blocks) {
      FUZZ_CHECK(std::isfinite(b.block.t0_s) && std::isfinite(b.block.dt_s) && b.block.dt_s >= 0);
      FUZZ_CHECK(b.block.dt_s > 0 || b.block.values.size() <= 1);
      for (const auto& v : b.block.values) FUZZ_CHECK(!v || std::isfinite(*v));
    }
    for (const Publication& p : out.publications) FUZZ_CHECK(p.topic == "spBv1.0/g/NCMD/e");
  }
}

void check_edge_node(std::string_view input) {
  CatalogueSpec spec;
  spec.rope_count = 2;
  spec.harmonic_count = 1;
  spec.alarms = {{catenary::alarm::imbalance_id(1), "%"}};
  EdgeNode node({"g", "e", "d", "host", "sparkplug"}, Catalogue::build(spec), std::nullopt);
  node.prepare_connect(1765650000.0);
  node.on_connected(1765650000.0);
  for (const char* topic : {"spBv1.0/STATE/host", "spBv1.0/g/NCMD/e", "spBv1.0/g/DCMD/e/d"}) {
    const EdgeOutput out = node.on_message(topic, input, 1765650001.0);
    for (const Publication& p : out.publications)
      FUZZ_CHECK(p.topic == "spBv1.0/g/NBIRTH/e" || p.topic == "spBv1.0/g/DBIRTH/e/d" || p.topic == "spBv1.0/g/NDEATH/e");
    for (const NativeCommand& c : out.commands)
      FUZZ_CHECK(c.name == "alarm/ack" || c.name == "alarm/shelve" || c.name == "alarm/unshelve");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  check_decode(input);
  check_gateway(input);
  check_edge_node(input);
  return 0;
}
