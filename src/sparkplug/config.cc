#include "catenary/sparkplug/config.h"

#include <cmath>

#include "catenary/sparkplug/topic.h"

namespace catenary::sparkplug {

const char* output_mode_name(OutputMode mode) {
  switch (mode) {
    case OutputMode::kNative: return "native";
    case OutputMode::kSparkplug: return "sparkplug";
    case OutputMode::kBoth: return "both";
  }
  return "native";
}

SparkplugOptions default_options(const std::string& site, const std::string& hoist) {
  SparkplugOptions o;
  o.group_id = site;
  o.edge_node_id = "catenaryd-" + hoist;
  o.device_id = hoist;
  return o;
}

std::vector<OptionProblem> validate(const SparkplugOptions& o) {
  std::vector<OptionProblem> out;
  auto id = [&](const std::string& key, const std::string& value, const char* what) {
    if (std::string why = check_id(value); !why.empty())
      out.push_back({key, std::string(what) + " \"" + value + "\" " + why});
  };
  id("group_id", o.group_id, "the group id");
  id("edge_node_id", o.edge_node_id, "the edge node id");
  id("device_id", o.device_id, "the device id (the hoist id)");
  if (!o.primary_host_id.empty()) id("primary_host_id", o.primary_host_id, "the primary host id");
  if (!(o.reorder_timeout_s >= 0 && o.reorder_timeout_s <= 600))
    out.push_back({"reorder_timeout_s", "expected a number in [0, 600] s"});
  if (!(o.rebirth_min_interval_s >= 0 && o.rebirth_min_interval_s <= 3600))
    out.push_back({"rebirth_min_interval_s", "expected a number in [0, 3600] s"});
  for (size_t i = 0; i < o.channels.size(); ++i) {
    const ChannelSource& c = o.channels[i];
    const std::string key = "channels/" + std::to_string(i) + "/";
    const std::string name = ingest::channel_name(c.channel);
    id(key + "group_id", c.source.group_id, "the group id");
    id(key + "edge_node_id", c.source.edge_node_id, "the edge node id");
    if (!c.source.device_id.empty()) id(key + "device_id", c.source.device_id, "the device id");
    if (c.source.metric.empty()) out.push_back({key + "metric", "the metric name is empty"});
    if (!std::isfinite(c.scale) || c.scale == 0) out.push_back({key + "scale", "expected a finite number other than 0"});
    if (!std::isfinite(c.offset)) out.push_back({key + "offset", "expected a finite number"});
    for (size_t j = 0; j < i; ++j) {
      if (o.channels[j].channel == c.channel)
        out.push_back({key + "channel", name + " has a Sparkplug source already (channels/" + std::to_string(j) + ")"});
      else if (o.channels[j].source == c.source)
        out.push_back({key + "metric", "metric \"" + c.source.metric + "\" feeds " +
                                           ingest::channel_name(o.channels[j].channel) + " already"});
    }
  }
  return out;
}

namespace {

// The key path of a validate() key: section keys below `path`, "channels/<i>/<leaf>" below
// where that channel's source was read (its scale and offset one level up, in the entry).
std::string key_path(const std::string& key, const std::string& path, const std::vector<std::string>& channel_paths) {
  if (key.rfind("channels/", 0) != 0) return path + "/" + key;
  const size_t slash = key.find('/', 9);
  const size_t i = std::stoul(key.substr(9, slash - 9));
  const std::string leaf = key.substr(slash + 1);
  const std::string source = i < channel_paths.size() ? channel_paths[i] : "/channels/?";
  if (leaf == "channel") return source;
  if (leaf == "scale" || leaf == "offset") return source.substr(0, source.rfind('/')) + "/" + leaf;
  return source + "/" + leaf;
}

}  // namespace

SparkplugOptions read_options(const nlohmann::json* section, const std::string& path, const std::string& site,
                              const std::string& hoist, std::vector<ChannelSource> channels,
                              const std::vector<std::string>& channel_paths, json::Problems& problems) {
  SparkplugOptions o = default_options(site, hoist);
  o.channels = std::move(channels);
  if (section) {
    json::ObjectReader r(*section, path, problems);
    if (const auto mode = r.choice("output", {"native", "sparkplug", "both"}, false))
      o.output = *mode == "sparkplug" ? OutputMode::kSparkplug : *mode == "both" ? OutputMode::kBoth : OutputMode::kNative;
    o.group_id = r.string("group_id", false).value_or(o.group_id);
    o.edge_node_id = r.string("edge_node_id", false).value_or(o.edge_node_id);
    o.primary_host_id = r.string("primary_host_id", false).value_or("");
    o.client_id = r.string("client_id", false).value_or("");
    o.reorder_timeout_s = r.number_or("reorder_timeout_s", o.reorder_timeout_s, json::Range::between(0, 600));
    o.rebirth_min_interval_s = r.number_or("rebirth_min_interval_s", o.rebirth_min_interval_s, json::Range::between(0, 3600));
    r.finish();
  }
  for (const OptionProblem& p : validate(o)) {
    // The hoist file gives the defaults: name where a default came from.
    const bool from_hoist = (p.key == "group_id" && (!section || !section->contains("group_id"))) ||
                            (p.key == "edge_node_id" && (!section || !section->contains("edge_node_id"))) ||
                            p.key == "device_id";
    problems.add(key_path(p.key, path, channel_paths), p.what + (from_hoist ? " (taken from the hoist file: set it here)" : ""));
  }
  return o;
}

std::optional<ChannelSource> read_channel_source(const nlohmann::json& value, const std::string& path,
                                                 ingest::ChannelId channel, double scale, double offset,
                                                 json::Problems& problems) {
  const size_t before = problems.list().size();
  json::ObjectReader r(value, path, problems);
  ChannelSource c;
  c.channel = channel;
  c.scale = scale;
  c.offset = offset;
  c.source.group_id = r.string("group_id").value_or("");
  c.source.edge_node_id = r.string("edge_node_id").value_or("");
  c.source.device_id = r.string("device_id", false).value_or("");
  c.source.metric = r.string("metric").value_or("");
  r.finish();
  if (problems.list().size() != before) return std::nullopt;
  return c;
}

EdgeNodeOptions edge_node_options(const SparkplugOptions& o) {
  EdgeNodeOptions e;
  e.group_id = o.group_id;
  e.edge_node_id = o.edge_node_id;
  e.device_id = o.device_id;
  e.primary_host_id = o.primary_host_id;
  return e;
}

GatewayInputOptions gateway_options(const SparkplugOptions& o) {
  return {o.channels, o.reorder_timeout_s, o.rebirth_min_interval_s};
}

}  // namespace catenary::sparkplug
