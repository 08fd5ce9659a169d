// Sensor channels fed by Sparkplug B gateways (docs/sparkplug.md, "Gateways in"): a
// configured channel names a metric of an edge node (or of one of its devices) instead of a
// topic. This is the host-application side of Sparkplug, for the metrics it is told about:
// births map names to aliases, a new birth remaps, data that cannot be placed asks for a
// rebirth (NCMD), a death matched by bdSeq makes the channels stale at once. Pure: messages
// and times come in as arguments, sample blocks, notices and the NCMDs to publish go out.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "catenary/ingest/channel.h"
#include "catenary/ingest/sample_block.h"
#include "catenary/sparkplug/edge_node.h"
#include "catenary/sparkplug/payload.h"

namespace catenary::sparkplug {

// The metric property that carries the sample period of an array of samples, in seconds
// (Double). See docs/sparkplug.md, "Arrays of samples".
inline constexpr const char* kPeriodProperty = "dt_s";

// Which Sparkplug metric a channel reads.
struct MetricSource {
  std::string group_id;
  std::string edge_node_id;
  std::string device_id;  // "": a metric of the edge node itself (NBIRTH/NDATA)
  std::string metric;     // the metric's name in the birth
  friend bool operator==(const MetricSource&, const MetricSource&) = default;
};

// One channel fed from Sparkplug: value (channel unit) = raw * scale + offset.
struct ChannelSource {
  ingest::ChannelId channel;
  MetricSource source;
  double scale = 1;
  double offset = 0;
};

struct GatewayInputOptions {
  std::vector<ChannelSource> channels;
  // A missing sequence number may still come this long (messages on different topics can
  // arrive out of order); then a rebirth is requested. 0: at once.
  double reorder_timeout_s = 2;
  // At most one rebirth request per edge node this often (a storm of them helps nobody).
  double rebirth_min_interval_s = 5;
};

struct ChannelBlock {
  ingest::ChannelId channel;
  ingest::SampleBlock block;  // event time (the metric's timestamps), channel unit
};

// The channel's source is gone (NDEATH, DDEATH, the connection lost): stale from t_s on.
struct StaleNotice {
  ingest::ChannelId channel;
  double t_s = 0;
  std::string reason;
};

struct GatewayOutput {
  std::vector<ChannelBlock> blocks;
  std::vector<StaleNotice> stale;
  std::vector<Publication> publications;  // rebirth requests (NCMD)
  std::vector<std::string> problems;      // for a rate-limited log
};

struct GatewayCounters {
  std::uint64_t messages = 0;
  std::uint64_t bad_messages = 0;      // undecodable payloads, wrong topics
  std::uint64_t samples = 0;
  std::uint64_t rebirth_requests = 0;
  std::uint64_t seq_gaps = 0;          // missing sequence numbers that never came
  std::uint64_t dropped_metrics = 0;   // values that could not be placed (unknown alias, no birth, no period)
  std::uint64_t deaths = 0;            // NDEATH/DDEATH that made channels stale
};

class GatewayInput {
 public:
  // The options must be valid (validate() of the configuration checks them).
  explicit GatewayInput(GatewayInputOptions options);

  // NBIRTH, NDEATH, NDATA of every edge node named, and DBIRTH, DDEATH, DDATA of every
  // device named, at QoS 1 (the NDEATH will comes at QoS 1).
  std::vector<Subscription> subscriptions() const;

  GatewayOutput on_message(std::string_view topic, std::string_view payload, double now_s);
  // Timers: a reorder timeout that ran out asks for a rebirth. Call it every second or so.
  GatewayOutput tick(double now_s);
  // Our own connection is gone: every channel is stale, every node must be born again.
  GatewayOutput on_connection_lost(double now_s);

  const GatewayCounters& counters() const { return counters_; }

 private:
  struct MetricInfo {
    DataType datatype = DataType::kUnknown;
    std::optional<double> period_s;
  };
  struct Scope {  // the metrics of the node itself or of one device, as its birth declared
    bool born = false;
    std::unordered_map<std::uint64_t, std::string> alias_to_name;
    std::unordered_map<std::string, MetricInfo> metrics;
  };
  struct Node {
    std::string group_id, edge_node_id;
    bool born = false;
    std::optional<std::uint64_t> bd_seq;
    bool seq_known = false;
    std::uint8_t expected_seq = 0;
    std::set<std::uint8_t> missing;
    std::optional<double> reorder_since_s;
    std::optional<double> last_rebirth_s;
    Scope node;
    std::map<std::string, Scope> devices;
  };

  Node* find_node(const std::string& group, const std::string& edge);
  void birth(Node& n, Scope& scope, const Payload& p);
  void data(Node& n, Scope& scope, const std::string& device, const Payload& p, double now_s, GatewayOutput& out);
  void make_stale(const Node& n, const std::string* device, double t_s, const std::string& reason, GatewayOutput& out);
  void check_seq(Node& n, const Payload& p, const std::string& what, double now_s, GatewayOutput& out);
  void check_reorder(Node& n, double now_s, GatewayOutput& out);
  void request_rebirth(Node& n, double now_s, const std::string& why, GatewayOutput& out);
  // Channel indices of a metric of (device, name) of a node, or nullptr.
  const std::vector<size_t>* channels_of(const Node& n, const std::string& device, const std::string& metric) const;

  GatewayInputOptions options_;
  std::vector<Node> nodes_;
  // "group\nedge\ndevice\nmetric" -> channels
  std::unordered_map<std::string, std::vector<size_t>> by_metric_;
  GatewayCounters counters_;
};

}  // namespace catenary::sparkplug
