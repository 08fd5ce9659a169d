// The `sparkplug` section of catenaryd.json and a channel's Sparkplug source (documented in
// docs/sparkplug.md, "Configuration"): a plain options struct, one validation, and the
// readers from JSON that report problems by key path.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "catenary/ingest/channel.h"
#include "catenary/json/reader.h"
#include "catenary/sparkplug/edge_node.h"
#include "catenary/sparkplug/gateway_input.h"

namespace catenary::sparkplug {

enum class OutputMode {
  kNative,     // the native topics only (the default)
  kSparkplug,  // Sparkplug B only
  kBoth,
};
const char* output_mode_name(OutputMode mode);  // "native", "sparkplug", "both"

struct SparkplugOptions {
  OutputMode output = OutputMode::kNative;
  std::string group_id;         // default: the hoist file's site
  std::string edge_node_id;     // default: catenaryd-<hoist>
  std::string device_id;        // the hoist id (not configurable: one device per hoist)
  std::string primary_host_id;  // "": none
  std::string client_id;        // the edge node's MQTT client id; "": the daemon derives one
  double reorder_timeout_s = 2;
  double rebirth_min_interval_s = 5;
  std::vector<ChannelSource> channels;  // the channels read from Sparkplug gateways

  bool publishes_native() const { return output != OutputMode::kSparkplug; }
  bool publishes_sparkplug() const { return output != OutputMode::kNative; }
};

// One problem: the key (relative to the section, e.g. "group_id" or "channels/2/metric")
// and what is wrong with its value.
struct OptionProblem {
  std::string key;
  std::string what;
};

// Every problem of the options (Ceres' Options::IsValid, returning all of them): ids that
// are empty or contain '+', '/', '#'; negative times; a scale that is zero or not finite;
// two channels on one metric; one channel with two sources. Empty when valid.
std::vector<OptionProblem> validate(const SparkplugOptions& options);

// Defaults from the hoist file: group_id = site, edge_node_id = catenaryd-<hoist>,
// device_id = hoist.
SparkplugOptions default_options(const std::string& site, const std::string& hoist);

// Reads the `sparkplug` object at `path` (nullptr: absent, the defaults), takes the
// channel sources read from the `channels` entries (read_channel_source; `channel_paths[i]`
// is where channels[i] was read, e.g. "/channels/3/sparkplug"), then validates; every
// problem goes to `problems` with its key path (e.g. "/sparkplug/group_id: the group id
// \"a/b\" contains '/' ...", "/channels/3/sparkplug/metric: ...", "/channels/3/scale: ...").
SparkplugOptions read_options(const nlohmann::json* section, const std::string& path,
                              const std::string& site, const std::string& hoist,
                              std::vector<ChannelSource> channels, const std::vector<std::string>& channel_paths,
                              json::Problems& problems);

// A channel's Sparkplug source: the "sparkplug" object of a `channels` entry,
//   {"group_id": ..., "edge_node_id": ..., "device_id": ... (optional), "metric": ...},
// read at `path` (e.g. "/channels/3/sparkplug") for `channel` with the entry's scale and
// offset. nullopt when a key is missing or of the wrong type (reported). Ids and the rest are
// checked by validate() once the source is in SparkplugOptions::channels.
std::optional<ChannelSource> read_channel_source(const nlohmann::json& value, const std::string& path,
                                                 ingest::ChannelId channel, double scale, double offset,
                                                 json::Problems& problems);

// The options of the two parts, from valid options.
EdgeNodeOptions edge_node_options(const SparkplugOptions& options);
GatewayInputOptions gateway_options(const SparkplugOptions& options);

}  // namespace catenary::sparkplug
