#include "catenary/sparkplug/edge_node.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "catenary/sparkplug/topic.h"

namespace catenary::sparkplug {

namespace {

constexpr const char* kRebirth = "Node Control/Rebirth";
constexpr const char* kBdSeq = "bdSeq";

Metric make_metric(std::optional<std::string> name, std::optional<std::uint64_t> alias, DataType type,
                   Value value, std::uint64_t t_ms) {
  Metric m;
  m.name = std::move(name);
  m.alias = alias;
  m.datatype = type;
  m.value = std::move(value);
  m.timestamp_ms = t_ms;
  return m;
}

// The value a metric has before its first update: null, except for the command metrics
// (written by hosts, never read back), which rest at false and 0.
Value idle_value(const MetricDefinition& d) {
  if (!d.writable) return std::monostate{};
  if (d.datatype == DataType::kBoolean) return false;
  if (d.datatype == DataType::kDouble) return 0.0;
  return std::monostate{};
}

std::string bytes(const Payload& p) {
  std::string error;
  std::string out = encode_payload(p, &error);
  // Every value comes from the catalogue's own types: a failure is a programming error.
  if (!error.empty()) throw std::logic_error("sparkplug: " + error);
  return out;
}

}  // namespace

// ---- MemoryForwardStore ----

bool MemoryForwardStore::append(const std::string& record) {
  if (records_.size() >= max_records_) return false;
  records_.push_back({next_id_++, record});
  return true;
}

std::vector<ForwardStore::Record> MemoryForwardStore::pending() const {
  return {records_.begin(), records_.end()};
}

void MemoryForwardStore::remove(std::uint64_t id) {
  std::erase_if(records_, [id](const Record& r) { return r.id == id; });
}

// ---- EdgeNode ----

EdgeNode::EdgeNode(EdgeNodeOptions options, Catalogue catalogue, std::optional<std::uint8_t> last_bd_seq,
                   ForwardStore* store)
    : options_(std::move(options)), catalogue_(std::move(catalogue)), store_(store), bd_seq_(last_bd_seq) {
  reset_values();
}

void EdgeNode::reset_values() {
  current_.assign(catalogue_.size(), {});
  for (size_t i = 0; i < catalogue_.size(); ++i) current_[i].value = idle_value(catalogue_.metrics()[i]);
  sent_.assign(catalogue_.size(), Value{});
  for (size_t i = 0; i < catalogue_.size(); ++i) sent_[i] = current_[i].value;
}

ConnectPlan EdgeNode::prepare_connect(double now_s) {
  // bdSeq starts at 0 and grows by one per CONNECT, 255 wrapping to 0 (uint8 arithmetic).
  bd_seq_ = bd_seq_ ? static_cast<std::uint8_t>(*bd_seq_ + 1) : std::uint8_t{0};
  return {*bd_seq_, ndeath(now_s)};
}

Publication EdgeNode::ndeath(double now_s) const {
  Payload p;
  p.timestamp_ms = to_ms(now_s);  // the specification allows it; hosts go by bdSeq
  p.metrics.push_back(make_metric(std::string(kBdSeq), std::nullopt, DataType::kInt64,
                                  std::int64_t{bd_seq_.value_or(0)}, to_ms(now_s)));
  return {format_topic(node_topic(MessageType::kNDeath, options_.group_id, options_.edge_node_id)), bytes(p), 1,
          false, std::nullopt};
}

std::vector<Subscription> EdgeNode::subscriptions() const {
  std::vector<Subscription> out = {
      {format_topic(node_topic(MessageType::kNCmd, options_.group_id, options_.edge_node_id)), 1},
      {format_topic(device_topic(MessageType::kDCmd, options_.group_id, options_.edge_node_id, options_.device_id)), 1}};
  if (!options_.primary_host_id.empty()) out.push_back({state_topic(options_.primary_host_id), 1});
  return out;
}

std::uint64_t EdgeNode::next_seq() { return seq_++; }  // uint8: 255 wraps to 0

EdgeOutput EdgeNode::on_connected(double now_s) {
  EdgeOutput out;
  connected_ = true;
  forwarded_this_session_ = false;
  if (!options_.primary_host_id.empty()) {
    // Wait for the host's STATE on this connection (retained: it comes with the subscription).
    state_ = SessionState::kWaitingForHost;
    return out;
  }
  births(now_s, out);
  return out;
}

void EdgeNode::on_connection_lost(double /*now_s*/) {
  connected_ = false;
  state_ = SessionState::kDisconnected;
}

void EdgeNode::births(double now_s, EdgeOutput& out) {
  const std::uint64_t t = to_ms(now_s);
  seq_ = 0;
  Payload node;
  node.timestamp_ms = t;
  node.seq = next_seq();
  node.metrics.push_back(make_metric(std::string(kBdSeq), bd_seq_alias(), DataType::kInt64,
                                     std::int64_t{bd_seq_.value_or(0)}, t));
  // No alias: a host must be able to ask for a rebirth knowing nothing of this node.
  node.metrics.push_back(make_metric(std::string(kRebirth), std::nullopt, DataType::kBoolean, false, t));
  out.publications.push_back(
      {format_topic(node_topic(MessageType::kNBirth, options_.group_id, options_.edge_node_id)), bytes(node), 0, false,
       std::nullopt});

  Payload device;
  device.timestamp_ms = t;
  device.seq = next_seq();
  device.metrics.reserve(catalogue_.size());
  for (size_t i = 0; i < catalogue_.size(); ++i) {
    const MetricDefinition& d = catalogue_.metrics()[i];
    Metric m = make_metric(d.name, d.alias, d.datatype, current_[i].value,
                           current_[i].timestamp_ms ? current_[i].timestamp_ms : t);
    if (!d.unit.empty()) m.properties.push_back({"engUnit", DataType::kString, d.unit});
    device.metrics.push_back(std::move(m));
    sent_[i] = current_[i].value;
  }
  out.publications.push_back({format_topic(device_topic(MessageType::kDBirth, options_.group_id,
                                                        options_.edge_node_id, options_.device_id)),
                              bytes(device), 0, false, std::nullopt});
  state_ = SessionState::kOnline;
  ++counters_.births;
  if (store_and_forward() && !forwarded_this_session_) forward_stored(now_s, out);
}

Publication EdgeNode::ddata(std::vector<Metric> metrics, double now_s, std::optional<std::uint64_t> stored_id) {
  Payload p;
  p.timestamp_ms = to_ms(now_s);
  p.seq = next_seq();
  p.metrics = std::move(metrics);
  return {format_topic(device_topic(MessageType::kDData, options_.group_id, options_.edge_node_id, options_.device_id)),
          bytes(p), 0, false, stored_id};
}

// The store's records as historical DDATA by alias, oldest first; metrics that the present
// catalogue no longer has (a reload in between) are left out.
void EdgeNode::forward_stored(double now_s, EdgeOutput& out) {
  forwarded_this_session_ = true;
  for (const ForwardStore::Record& r : store_->pending()) {
    std::string error;
    const auto stored = decode_payload(r.bytes, &error);
    std::vector<Metric> metrics;
    if (stored) {
      for (const Metric& s : stored->metrics) {
        const auto i = s.name ? catalogue_.index(*s.name) : std::nullopt;
        if (!i || catalogue_.metrics()[*i].datatype != s.datatype) continue;
        Metric m = make_metric(std::nullopt, catalogue_.metrics()[*i].alias, s.datatype, s.value,
                               s.timestamp_ms.value_or(0));
        m.send_datatype = false;
        m.is_historical = true;
        metrics.push_back(std::move(m));
      }
    } else {
      out.problems.push_back("store-and-forward record " + std::to_string(r.id) + " dropped: " + error);
    }
    if (metrics.empty()) {
      store_->remove(r.id);
      continue;
    }
    out.publications.push_back(ddata(std::move(metrics), now_s, r.id));
    ++counters_.forwarded;
  }
}

EdgeOutput EdgeNode::update(const std::vector<MetricUpdate>& updates, double now_s) {
  EdgeOutput out;
  std::vector<std::pair<size_t, std::uint64_t>> changed;  // index, timestamp
  for (const MetricUpdate& u : updates) {
    if (u.index >= current_.size()) continue;
    // NaN carries no value: Sparkplug's is_null says so explicitly.
    Value v = u.value;
    if (const auto* d = std::get_if<double>(&v); d && !std::isfinite(*d)) v = std::monostate{};
    current_[u.index] = {v, u.timestamp_ms};
    if (sent_[u.index] == v) continue;  // report by exception
    changed.emplace_back(u.index, u.timestamp_ms);
  }
  if (changed.empty()) return out;
  // Values in time order within the message (required for non-historical metrics).
  std::stable_sort(changed.begin(), changed.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const bool online = state_ == SessionState::kOnline;
  if (!online && !store_and_forward()) return out;  // the next birth carries the latest values
  std::vector<Metric> metrics;
  metrics.reserve(changed.size());
  for (const auto& [i, t] : changed) {
    const MetricDefinition& d = catalogue_.metrics()[i];
    sent_[i] = current_[i].value;
    Metric m = make_metric(online ? std::nullopt : std::optional<std::string>(d.name),
                           online ? std::optional<std::uint64_t>(d.alias) : std::nullopt, d.datatype,
                           current_[i].value, t);
    m.send_datatype = !online;  // DATA messages go by the birth's types; stored records keep theirs
    metrics.push_back(std::move(m));
  }
  if (online) {
    counters_.metrics_sent += metrics.size();
    ++counters_.data_messages;
    out.publications.push_back(ddata(std::move(metrics), now_s, std::nullopt));
    return out;
  }
  // Kept for the host: names and types, so that a later catalogue can still place them.
  Payload record;
  record.timestamp_ms = to_ms(now_s);
  record.metrics = std::move(metrics);
  if (store_->append(bytes(record))) ++counters_.stored;
  else ++counters_.store_refused, out.problems.push_back("store-and-forward store refused a record: its values are lost");
  return out;
}

EdgeOutput EdgeNode::disconnect(double now_s) {
  EdgeOutput out;
  if (connected_) out.publications.push_back(ndeath(now_s));
  connected_ = false;
  state_ = SessionState::kDisconnected;
  return out;
}

EdgeOutput EdgeNode::replace_catalogue(Catalogue catalogue, double now_s) {
  std::vector<Current> old_current = std::move(current_);
  const Catalogue old = std::move(catalogue_);
  catalogue_ = std::move(catalogue);
  reset_values();
  for (size_t i = 0; i < old.size(); ++i) {
    const auto j = catalogue_.index(old.metrics()[i].name);
    if (j && catalogue_.metrics()[*j].datatype == old.metrics()[i].datatype && !catalogue_.metrics()[*j].writable)
      current_[*j] = old_current[i];
  }
  EdgeOutput out;
  if (state_ == SessionState::kOnline) births(now_s, out);
  return out;
}

EdgeOutput EdgeNode::on_message(std::string_view topic_text, std::string_view payload, double now_s) {
  EdgeOutput out;
  std::string error;
  const auto topic = parse_topic(topic_text, &error);
  if (!topic) {
    out.problems.push_back(error);
    return out;
  }
  if (topic->type == MessageType::kState) {
    if (topic->host_id == options_.primary_host_id && !options_.primary_host_id.empty()) on_state(payload, now_s, out);
    else out.problems.push_back("STATE of host \"" + topic->host_id + "\" ignored: not the primary host");
    return out;
  }
  const bool ours = topic->group_id == options_.group_id && topic->edge_node_id == options_.edge_node_id;
  if (ours && topic->type == MessageType::kNCmd) on_ncmd(payload, now_s, out);
  else if (ours && topic->type == MessageType::kDCmd && topic->device_id == options_.device_id) on_dcmd(payload, out);
  else out.problems.push_back("message on " + std::string(topic_text) + " ignored: not a command to this edge node");
  return out;
}

// STATE: {"online": bool, "timestamp": ms}. A timestamp older than the newest one seen is a
// will of an earlier host session arriving late: ignored.
void EdgeNode::on_state(std::string_view payload, double now_s, EdgeOutput& out) {
  const auto doc = nlohmann::json::parse(payload, nullptr, false);
  const auto online = doc.is_object() ? doc.find("online") : doc.end();
  const auto ts = doc.is_object() ? doc.find("timestamp") : doc.end();
  if (!doc.is_object() || online == doc.end() || !online->is_boolean() || ts == doc.end() ||
      !ts->is_number_unsigned()) {
    out.problems.push_back("STATE of host \"" + options_.primary_host_id +
                           "\" ignored: expected {\"online\": true|false, \"timestamp\": <ms>}");
    return;
  }
  const std::uint64_t t = ts->get<std::uint64_t>();
  if (host_state_ms_ && t < *host_state_ms_) {
    ++counters_.stale_states;
    out.problems.push_back("STATE of host \"" + options_.primary_host_id + "\" ignored: its timestamp " +
                           std::to_string(t) + " is older than " + std::to_string(*host_state_ms_));
    return;
  }
  host_state_ms_ = t;
  if (online->get<bool>()) {
    if (state_ == SessionState::kWaitingForHost) births(now_s, out);
    return;
  }
  if (state_ == SessionState::kOnline) {
    // The session ends: NDEATH, disconnect, connect anew and wait for the host there.
    out.publications.push_back(ndeath(now_s));
    out.disconnect = true;
    connected_ = false;
    state_ = SessionState::kDisconnected;
  }
}

void EdgeNode::on_ncmd(std::string_view payload, double now_s, EdgeOutput& out) {
  std::string error;
  const auto p = decode_payload(payload, &error);
  if (!p) {
    ++counters_.bad_commands;
    out.problems.push_back("NCMD ignored: " + error);
    return;
  }
  bool rebirth = false;
  for (const Metric& m : p->metrics) {
    if (m.name == std::string(kRebirth)) {
      const auto v = resolve(m.value, DataType::kBoolean, &error);
      if (v && std::get_if<bool>(&*v) && std::get<bool>(*v)) rebirth = true;
      continue;
    }
    ++counters_.bad_commands;
    out.problems.push_back("NCMD metric " + (m.name ? "\"" + *m.name + "\"" : "alias " + std::to_string(m.alias.value_or(0))) +
                           " ignored: the node takes only \"Node Control/Rebirth\"");
  }
  if (!rebirth) return;
  if (state_ != SessionState::kOnline) {
    out.problems.push_back("rebirth request ignored: no Sparkplug session (waiting for the primary host or disconnected)");
    return;
  }
  ++counters_.rebirths;
  births(now_s, out);  // same bdSeq: the session (and its will) go on
}

void EdgeNode::on_dcmd(std::string_view payload, EdgeOutput& out) {
  std::string error;
  const auto p = decode_payload(payload, &error);
  if (!p) {
    ++counters_.bad_commands;
    out.problems.push_back("DCMD ignored: " + error);
    return;
  }
  for (const Metric& m : p->metrics) {
    std::optional<size_t> i;
    if (m.alias) i = catalogue_.index_of_alias(*m.alias);
    else if (m.name) i = catalogue_.index(*m.name);
    // Built by append: GCC 12 warns falsely (-Wrestrict, PR 105651) on "literal" + string here.
    std::string what = m.alias ? std::string("alias ") : std::string("\"");
    what.append(m.alias ? std::to_string(*m.alias) : m.name.value_or("") + '"');
    auto refuse = [&](const std::string& why) {
      ++counters_.bad_commands;
      out.problems.push_back("DCMD metric " + what + " ignored: " + why);
    };
    if (!i) {
      refuse("no such metric in the DBIRTH");
      continue;
    }
    const MetricDefinition& d = catalogue_.metrics()[*i];
    if (!d.writable) {
      refuse(d.name + " is read-only");
      continue;
    }
    // "alarm/<type>/<subject>/<leaf>"
    const size_t leaf_at = d.name.rfind('/');
    const std::string alarm = d.name.substr(6, leaf_at - 6);
    const std::string leaf = d.name.substr(leaf_at + 1);
    nlohmann::json body = {{"alarm", alarm}, {"by", options_.command_by}};
    const Value& v = m.value;  // typed, or the wire value when the DCMD carried no datatype
    if (leaf == "shelve_s") {
      const auto n = numbers(v);
      if (!n || n->size() != 1 || std::holds_alternative<bool>(v) || !std::isfinite((*n)[0]) || (*n)[0] <= 0) {
        refuse(d.name + " takes a number of seconds > 0");
        continue;
      }
      body["duration_s"] = (*n)[0];
      out.commands.push_back({"alarm/shelve", body.dump()});
    } else {
      const auto b = resolve(v, DataType::kBoolean, &error);
      if (!b || !std::holds_alternative<bool>(*b)) {
        refuse(d.name + " takes a Boolean");
        continue;
      }
      if (!std::get<bool>(*b)) continue;  // false asks for nothing
      out.commands.push_back({leaf == "ack" ? "alarm/ack" : "alarm/unshelve", body.dump()});
    }
    ++counters_.commands;
  }
}

}  // namespace catenary::sparkplug
