#include "catenary/sparkplug/gateway_input.h"

#include <algorithm>
#include <cmath>

#include "catenary/sparkplug/metric_tree.h"
#include "catenary/sparkplug/topic.h"

namespace catenary::sparkplug {

namespace {

std::string key(const std::string& group, const std::string& edge, const std::string& device, const std::string& metric) {
  return group + '\n' + edge + '\n' + device + '\n' + metric;
}

std::string node_text(const std::string& group, const std::string& edge) { return group + "/" + edge; }

std::optional<double> period_of(const Metric& m) {
  const Property* p = m.property(kPeriodProperty);
  if (!p) return std::nullopt;
  const auto n = numbers(p->value);
  if (!n || n->size() != 1 || !std::isfinite((*n)[0]) || (*n)[0] <= 0) return std::nullopt;
  return (*n)[0];
}

std::optional<std::uint64_t> bd_seq_of(const Payload& p) {
  for (const Metric& m : p.metrics) {
    if (m.name != std::string("bdSeq")) continue;
    if (const auto* u = std::get_if<std::uint64_t>(&m.value)) return *u;
    if (const auto* i = std::get_if<std::int64_t>(&m.value)) return static_cast<std::uint64_t>(*i);
  }
  return std::nullopt;
}

}  // namespace

GatewayInput::GatewayInput(GatewayInputOptions options) : options_(std::move(options)) {
  for (size_t i = 0; i < options_.channels.size(); ++i) {
    const MetricSource& s = options_.channels[i].source;
    Node* node = find_node(s.group_id, s.edge_node_id);
    if (!node) {
      node = &nodes_.emplace_back();
      node->group_id = s.group_id;
      node->edge_node_id = s.edge_node_id;
    }
    if (!s.device_id.empty()) node->devices[s.device_id];
    by_metric_[key(s.group_id, s.edge_node_id, s.device_id, s.metric)].push_back(i);
  }
}

GatewayInput::Node* GatewayInput::find_node(const std::string& group, const std::string& edge) {
  for (Node& n : nodes_)
    if (n.group_id == group && n.edge_node_id == edge) return &n;
  return nullptr;
}

const std::vector<size_t>* GatewayInput::channels_of(const Node& n, const std::string& device,
                                                     const std::string& metric) const {
  const auto it = by_metric_.find(key(n.group_id, n.edge_node_id, device, metric));
  return it == by_metric_.end() ? nullptr : &it->second;
}

std::vector<Subscription> GatewayInput::subscriptions() const {
  std::vector<Subscription> out;
  for (const Node& n : nodes_) {
    for (MessageType t : {MessageType::kNBirth, MessageType::kNDeath, MessageType::kNData})
      out.push_back({format_topic(node_topic(t, n.group_id, n.edge_node_id)), 1});
    for (const auto& [device, scope] : n.devices)
      for (MessageType t : {MessageType::kDBirth, MessageType::kDDeath, MessageType::kDData})
        out.push_back({format_topic(device_topic(t, n.group_id, n.edge_node_id, device)), 1});
  }
  return out;
}

void GatewayInput::request_rebirth(Node& n, double now_s, const std::string& why, GatewayOutput& out) {
  if (n.last_rebirth_s && now_s - *n.last_rebirth_s < options_.rebirth_min_interval_s) return;
  n.last_rebirth_s = now_s;
  Payload p;
  p.timestamp_ms = to_ms(now_s);  // NCMD: a timestamp, no seq
  Metric m;
  m.name = "Node Control/Rebirth";
  m.datatype = DataType::kBoolean;
  m.value = true;
  m.timestamp_ms = to_ms(now_s);
  p.metrics.push_back(m);
  out.publications.push_back(
      {format_topic(node_topic(MessageType::kNCmd, n.group_id, n.edge_node_id)), encode_payload(p), 0, false, std::nullopt});
  out.problems.push_back("rebirth requested from " + node_text(n.group_id, n.edge_node_id) + ": " + why);
  ++counters_.rebirth_requests;
}

void GatewayInput::make_stale(const Node& n, const std::string* device, double t_s, const std::string& reason,
                              GatewayOutput& out) {
  for (const ChannelSource& c : options_.channels) {
    if (c.source.group_id != n.group_id || c.source.edge_node_id != n.edge_node_id) continue;
    if (device && c.source.device_id != *device) continue;
    out.stale.push_back({c.channel, t_s, reason});
  }
}

void GatewayInput::birth(Node& n, Scope& scope, const Payload& p) {
  (void)n;
  scope = Scope{};
  scope.born = true;
  for (const Metric& m : p.metrics) {
    if (!m.name) continue;
    scope.metrics[*m.name] = {m.datatype, period_of(m)};
    if (m.alias) scope.alias_to_name[*m.alias] = *m.name;
  }
}

// Out-of-order arrivals within the reorder timeout are fine; a number that never comes asks
// for a rebirth (the specification's "Reorder Timeout").
void GatewayInput::check_seq(Node& n, const Payload& p, const std::string& what, double now_s, GatewayOutput& out) {
  if (!p.seq || *p.seq > 255) {
    out.problems.push_back(what + " from " + node_text(n.group_id, n.edge_node_id) + " without a seq 0..255");
    return;
  }
  const auto s = static_cast<std::uint8_t>(*p.seq);
  if (!n.seq_known) {
    n.seq_known = true;
    n.expected_seq = static_cast<std::uint8_t>(s + 1);
  } else if (s == n.expected_seq) {
    ++n.expected_seq;
  } else if (n.missing.erase(s)) {
    // a late one
  } else {
    const int ahead = static_cast<std::uint8_t>(s - n.expected_seq);  // 1..255 modulo 256
    if (ahead < 128) {
      for (std::uint8_t k = n.expected_seq; k != s; ++k) n.missing.insert(k);
      n.expected_seq = static_cast<std::uint8_t>(s + 1);
    } else {
      out.problems.push_back(what + " from " + node_text(n.group_id, n.edge_node_id) + ": seq " +
                             std::to_string(s) + " repeated or too old");
    }
  }
  if (n.missing.empty()) n.reorder_since_s.reset();
  else if (!n.reorder_since_s) n.reorder_since_s = now_s;
  check_reorder(n, now_s, out);
}

void GatewayInput::check_reorder(Node& n, double now_s, GatewayOutput& out) {
  if (!n.reorder_since_s || now_s - *n.reorder_since_s < options_.reorder_timeout_s) return;
  counters_.seq_gaps += n.missing.size();
  const std::string why = std::to_string(n.missing.size()) + " message(s) missing (seq " +
                          std::to_string(*n.missing.begin()) + (n.missing.size() > 1 ? ", ...)" : ")");
  n.missing.clear();
  n.reorder_since_s.reset();
  request_rebirth(n, now_s, why, out);
}

void GatewayInput::data(Node& n, Scope& scope, const std::string& device, const Payload& p, double now_s,
                        GatewayOutput& out) {
  const std::string where = node_text(n.group_id, n.edge_node_id) + (device.empty() ? "" : "/" + device);
  for (const Metric& m : p.metrics) {
    std::string name;
    if (m.alias) {
      const auto it = scope.alias_to_name.find(*m.alias);
      if (it == scope.alias_to_name.end()) {
        ++counters_.dropped_metrics;
        request_rebirth(n, now_s, "alias " + std::to_string(*m.alias) + " of " + where + " is not in its birth", out);
        continue;
      }
      name = it->second;
    } else if (m.name) {
      name = *m.name;
    } else {
      continue;
    }
    const std::vector<size_t>* channels = channels_of(n, device, name);
    if (!channels) continue;  // a metric no channel reads
    const auto info = scope.metrics.find(name);
    if (info == scope.metrics.end()) {
      ++counters_.dropped_metrics;
      request_rebirth(n, now_s, "metric \"" + name + "\" of " + where + " is not in its birth", out);
      continue;
    }
    std::string error;
    const DataType type = m.datatype != DataType::kUnknown ? m.datatype : info->second.datatype;
    const auto value = resolve(m.value, type, &error);
    if (!value) {
      ++counters_.dropped_metrics;
      out.problems.push_back("metric \"" + name + "\" of " + where + ": " + error);
      continue;
    }
    ingest::SampleBlock block;
    // The metric's timestamp is when its (first) sample was taken.
    const std::uint64_t t_ms = m.timestamp_ms.value_or(p.timestamp_ms.value_or(to_ms(now_s)));
    block.t0_s = double(t_ms) / 1000.0;
    if (std::holds_alternative<std::monostate>(*value)) {
      block.values.push_back(std::nullopt);  // a null value is a missing sample
    } else {
      const auto raw = numbers(*value);
      if (!raw) {
        ++counters_.dropped_metrics;
        out.problems.push_back("metric \"" + name + "\" of " + where + ": a " + datatype_name(type) + " is no sample");
        continue;
      }
      if (raw->size() > 1) {
        const auto period = period_of(m) ? period_of(m) : info->second.period_s;
        if (!period) {
          ++counters_.dropped_metrics;
          out.problems.push_back("metric \"" + name + "\" of " + where + ": an array of " + std::to_string(raw->size()) +
                                 " samples without the sample period (property \"" + kPeriodProperty + "\")");
          continue;
        }
        block.dt_s = *period;
      }
      block.values.assign(raw->begin(), raw->end());
    }
    for (size_t c : *channels) {
      const ChannelSource& src = options_.channels[c];
      ChannelBlock cb{src.channel, block};
      // A NaN or infinity (sent, or out of range once scaled) is no measurement: a gap.
      for (auto& v : cb.block.values) {
        if (v) *v = *v * src.scale + src.offset;
        if (v && !std::isfinite(*v)) v.reset();
      }
      counters_.samples += cb.block.values.size();
      out.blocks.push_back(std::move(cb));
    }
  }
}

GatewayOutput GatewayInput::on_message(std::string_view topic_text, std::string_view payload, double now_s) {
  GatewayOutput out;
  ++counters_.messages;
  std::string error;
  const auto topic = parse_topic(topic_text, &error);
  Node* n = topic && topic->type != MessageType::kState ? find_node(topic->group_id, topic->edge_node_id) : nullptr;
  if (!n) {
    ++counters_.bad_messages;
    out.problems.push_back(topic ? "message on " + std::string(topic_text) + " ignored: no channel reads this edge node"
                                 : error);
    return out;
  }
  const auto p = decode_payload(payload, &error);
  if (!p) {
    ++counters_.bad_messages;
    out.problems.push_back(std::string(topic_text) + ": " + error);
    return out;
  }
  const std::string what = message_type_name(topic->type);
  Scope* device = nullptr;
  if (is_device_message(topic->type)) {
    const auto it = n->devices.find(topic->device_id);
    if (it == n->devices.end()) return out;  // a device no channel reads
    device = &it->second;
  }
  switch (topic->type) {
    case MessageType::kNBirth:
      n->born = true;
      n->bd_seq = bd_seq_of(*p);
      n->seq_known = false;
      n->missing.clear();
      n->reorder_since_s.reset();
      check_seq(*n, *p, what, now_s, out);
      birth(*n, n->node, *p);
      for (auto& [id, scope] : n->devices) scope = Scope{};  // their DBIRTHs follow
      break;
    case MessageType::kNDeath: {
      const auto bd = bd_seq_of(*p);
      if (bd && n->bd_seq && *bd != *n->bd_seq) {
        out.problems.push_back("NDEATH of " + node_text(n->group_id, n->edge_node_id) + " with bdSeq " +
                               std::to_string(*bd) + " ignored: the session is bdSeq " + std::to_string(*n->bd_seq));
        break;
      }
      if (!bd) out.problems.push_back("NDEATH of " + node_text(n->group_id, n->edge_node_id) + " without bdSeq taken as the current session's");
      n->born = false;
      n->seq_known = false;
      n->missing.clear();
      n->reorder_since_s.reset();
      n->node = Scope{};
      for (auto& [id, scope] : n->devices) scope = Scope{};
      ++counters_.deaths;
      // The death time is our receive time: a will's own timestamp is that of the CONNECT.
      make_stale(*n, nullptr, now_s, "NDEATH of " + node_text(n->group_id, n->edge_node_id), out);
      break;
    }
    case MessageType::kDBirth:
    case MessageType::kDData:
    case MessageType::kDDeath:
    case MessageType::kNData:
      if (!n->born) {
        ++counters_.dropped_metrics;
        request_rebirth(*n, now_s, what + " before an NBIRTH", out);
        break;
      }
      check_seq(*n, *p, what, now_s, out);
      if (topic->type == MessageType::kDBirth) {
        birth(*n, *device, *p);
      } else if (topic->type == MessageType::kDDeath) {
        *device = Scope{};
        ++counters_.deaths;
        // A DDEATH is sent by the edge node itself: its timestamp is the device's death.
        make_stale(*n, &topic->device_id, p->timestamp_ms ? double(*p->timestamp_ms) / 1000.0 : now_s,
                   "DDEATH of " + node_text(n->group_id, n->edge_node_id) + "/" + topic->device_id, out);
      } else if (topic->type == MessageType::kDData && !device->born) {
        ++counters_.dropped_metrics;
        request_rebirth(*n, now_s, "DDATA of device \"" + topic->device_id + "\" before its DBIRTH", out);
      } else {
        data(*n, device ? *device : n->node, device ? topic->device_id : std::string(), *p, now_s, out);
      }
      break;
    default:
      break;  // commands to the node: not ours
  }
  return out;
}

GatewayOutput GatewayInput::tick(double now_s) {
  GatewayOutput out;
  for (Node& n : nodes_) check_reorder(n, now_s, out);
  return out;
}

GatewayOutput GatewayInput::on_connection_lost(double now_s) {
  GatewayOutput out;
  for (Node& n : nodes_) {
    n.born = false;
    n.seq_known = false;
    n.missing.clear();
    n.reorder_since_s.reset();
    n.node = Scope{};
    for (auto& [id, scope] : n.devices) scope = Scope{};
    make_stale(n, nullptr, now_s, "connection to the broker lost", out);
  }
  return out;
}

}  // namespace catenary::sparkplug
