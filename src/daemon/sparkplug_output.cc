#include "catenary/daemon/sparkplug_output.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "catenary/daemon/wall_clock.h"

namespace catenary::daemon {

namespace {

namespace fs = std::filesystem;

// Writes `bytes` to `path` durably: a temporary file beside it, fsync, rename.
bool write_durably(const std::string& path, const std::string& bytes, std::string* error) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (error) *error = tmp + ": cannot create: " + std::error_code(errno, std::generic_category()).message();
    return false;
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (error) *error = tmp + ": cannot write: " + std::error_code(errno, std::generic_category()).message();
      ::close(fd);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced || std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = path + ": cannot sync or rename: " + std::error_code(errno, std::generic_category()).message();
    return false;
  }
  return true;
}

std::string bd_seq_file(const std::string& state_dir) { return (fs::path(state_dir) / "sparkplug.json").string(); }

}  // namespace

std::optional<std::uint8_t> load_bd_seq(const std::string& state_dir, std::string* warning) {
  const std::string file = bd_seq_file(state_dir);
  std::ifstream in(file);
  if (!in) return std::nullopt;  // the first start: bdSeq 0
  std::stringstream text;
  text << in.rdbuf();
  const auto doc = nlohmann::json::parse(text.str(), nullptr, false);
  if (doc.is_object() && doc.contains("bd_seq") && doc["bd_seq"].is_number_unsigned() &&
      doc["bd_seq"].get<std::uint64_t>() <= 255)
    return static_cast<std::uint8_t>(doc["bd_seq"].get<std::uint64_t>());
  if (warning) *warning = file + ": expected {\"bd_seq\": <0..255>}; starting again from bdSeq 0";
  return std::nullopt;
}

bool save_bd_seq(const std::string& state_dir, std::uint8_t bd_seq, std::string* error) {
  return write_durably(bd_seq_file(state_dir), nlohmann::json{{"bd_seq", bd_seq}}.dump() + "\n", error);
}

// ---- FileForwardStore ----

FileForwardStore::FileForwardStore(std::string dir, std::size_t max_records)
    : dir_(std::move(dir)), max_records_(max_records) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".spb") {
      if (entry.path().extension() == ".tmp") fs::remove(entry.path(), ec);  // torn by a crash
      continue;
    }
    try {
      ids_.push_back(std::stoull(entry.path().stem().string()));
    } catch (const std::exception&) {
      warnings_.push_back(entry.path().string() + ": not a record of the forward store (ignored)");
    }
  }
  std::sort(ids_.begin(), ids_.end());
  if (!ids_.empty()) next_id_ = ids_.back() + 1;
}

std::string FileForwardStore::path_of(std::uint64_t id) const {
  char name[32];
  std::snprintf(name, sizeof name, "%020llu.spb", static_cast<unsigned long long>(id));
  return (fs::path(dir_) / name).string();
}

bool FileForwardStore::append(const std::string& record) {
  if (ids_.size() >= max_records_) return false;
  std::string why;
  if (!write_durably(path_of(next_id_), record, &why)) {
    warnings_.push_back(why);
    return false;
  }
  ids_.push_back(next_id_++);
  return true;
}

std::vector<sparkplug::ForwardStore::Record> FileForwardStore::pending() const {
  std::vector<Record> out;
  for (const std::uint64_t id : ids_) {
    std::ifstream in(path_of(id), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    if (!in) {
      warnings_.push_back(path_of(id) + ": cannot be read");
      continue;
    }
    out.push_back({id, bytes.str()});
  }
  return out;
}

void FileForwardStore::remove(std::uint64_t id) {
  std::error_code ec;
  fs::remove(path_of(id), ec);
  std::erase(ids_, id);
}

std::vector<std::string> FileForwardStore::take_warnings() {
  std::vector<std::string> out;
  out.swap(warnings_);
  return out;
}

// ---- SparkplugOutput ----

namespace {
std::optional<std::uint8_t> saved_bd_seq(const std::string& state_dir, spdlog::logger& log) {
  std::string warning;
  const auto b = load_bd_seq(state_dir, &warning);
  if (!warning.empty()) log.warn("sparkplug: {}", warning);
  return b;
}
}  // namespace

SparkplugOutput::SparkplugOutput(SparkplugOutputSettings settings, std::shared_ptr<spdlog::logger> logger)
    : settings_(std::move(settings)),
      logger_(logger ? std::move(logger) : spdlog::default_logger()),
      store_((fs::path(settings_.state_dir) / "sparkplug-forward").string(), settings_.max_forward_records),
      edge_(sparkplug::edge_node_options(settings_.options), sparkplug::Catalogue::build(settings_.catalogue),
            saved_bd_seq(settings_.state_dir, *logger_), &store_) {
  for (const auto& w : store_.take_warnings()) logger_->warn("sparkplug forward store: {}", w);
  if (store_.size() > 0)
    logger_->info("sparkplug: {} stored DDATA records from an earlier run are forwarded once the primary host is online",
                  store_.size());
}

SparkplugOutput::~SparkplugOutput() { stop(); }

mqtt::Options SparkplugOutput::client_options() const {
  // The broker's connection settings; the rest as the specification wants it
  // (EdgeNode::mqtt_requirements): MQTT 5 (the client's only version), Clean Start, no
  // session, the will set per connect by before_connect, subscriptions at QoS 1.
  const sparkplug::MqttRequirements req = sparkplug::EdgeNode::mqtt_requirements();
  mqtt::Options o = settings_.client;
  o.client_id = settings_.options.client_id.empty() ? settings_.client.client_id + "-spb" : settings_.options.client_id;
  o.clean_start = req.clean_start;
  o.session_expiry_s = req.session_expiry_s;
  o.will.reset();
  o.online_payload.clear();
  o.subscriptions.clear();
  for (const sparkplug::Subscription& s : edge_.subscriptions()) {
    // A retained command must not act again on every connection; the host's STATE is
    // retained on purpose (it says whether the host is online now).
    const bool state = s.topic.rfind("spBv1.0/STATE/", 0) == 0;
    o.subscriptions.push_back({s.topic, req.subscribe_qos,
                               state ? mqtt::RetainHandling::kSendOnSubscribe : mqtt::RetainHandling::kDoNotSend});
  }
  return o;
}

std::unique_ptr<mqtt::MqttClient> SparkplugOutput::make_client() {
  mqtt::Handlers h;
  h.before_connect = [this] { return before_connect(); };
  h.on_connected = [this](bool) { push({Event::Kind::kConnected, {}, {}}); };
  h.on_disconnected = [this](int) { push({Event::Kind::kLost, {}, {}}); };
  h.on_message = [this](mqtt::Message&& m) {
    push({Event::Kind::kMessage, std::move(m.topic), std::move(m.payload)});
  };
  return std::make_unique<mqtt::MqttClient>(client_options(), std::move(h), logger_);
}

bool SparkplugOutput::start(std::string* error) {
  client_ = make_client();
  if (!client_->start(error)) {
    client_.reset();
    return false;
  }
  return true;
}

void SparkplugOutput::stop() {
  if (!client_) return;
  {
    std::lock_guard lock(edge_mutex_);
    (void)edge_.disconnect(wall_s());  // its NDEATH is the will, which stop() publishes
  }
  client_->stop();
  client_.reset();
}

// On the network thread before each CONNECT: the next bdSeq, saved before it is used, and
// the NDEATH carrying it as the will.
std::optional<mqtt::Will> SparkplugOutput::before_connect() {
  std::lock_guard lock(edge_mutex_);
  const sparkplug::ConnectPlan plan = edge_.prepare_connect(wall_s());
  std::string why;
  if (!save_bd_seq(settings_.state_dir, plan.bd_seq, &why))
    logger_->error("sparkplug: cannot save bdSeq {} ({}): after a restart a host may take the new NBIRTH for an old one",
                   plan.bd_seq, why);
  return mqtt::Will{plan.will.topic, plan.will.payload, plan.will.qos, plan.will.retain, 0};
}

void SparkplugOutput::push(Event e) {
  std::lock_guard lock(events_mutex_);
  events_.push_back(std::move(e));
}

void SparkplugOutput::publish(const sparkplug::Publication& p) {
  const mqtt::PublishResult r = client_->publish(p.topic, p.payload, p.qos, p.retain);
  if (r.accepted()) {
    if (p.stored_id) store_.remove(*p.stored_id);
  } else {
    logger_->debug("sparkplug: not published to {}: {}", p.topic, r.error);
  }
}

void SparkplugOutput::handle(sparkplug::EdgeOutput out) {
  if (out.disconnect) {
    // The primary host went offline: the client's stop() publishes this connection's NDEATH
    // (its will), so the edge node's copy is not sent twice; then a new connection.
    reconnect_ = true;
  } else {
    for (const auto& p : out.publications) publish(p);
  }
  for (auto& c : out.commands) commands_.push_back({std::move(c.name), std::move(c.payload)});
  for (const auto& p : out.problems) logger_->warn("sparkplug: {}", p);
}

void SparkplugOutput::consume(const std::vector<wire::OutMessage>& messages, double now_s,
                              std::vector<wire::OutMessage>& /*more*/) {
  if (!client_) return;
  std::lock_guard lock(edge_mutex_);
  std::vector<sparkplug::MetricUpdate> updates;
  for (const wire::OutMessage& m : messages) {
    sparkplug::MapResult r = sparkplug::map_message(edge_.catalogue(), m, now_s);
    if (!r.problem.empty() && map_problems_++ < 20) logger_->warn("sparkplug: {}: {}", m.path, r.problem);
    updates.insert(updates.end(), r.updates.begin(), r.updates.end());
  }
  if (!updates.empty()) handle(edge_.update(updates, now_s));
  for (const auto& w : store_.take_warnings()) logger_->error("sparkplug forward store: {}", w);
}

std::vector<service::InboundCommand> SparkplugOutput::take_commands() {
  std::vector<service::InboundCommand> out;
  out.swap(commands_);
  return out;
}

void SparkplugOutput::tick(double now_s, std::vector<wire::OutMessage>& /*more*/) {
  if (!client_) return;
  std::vector<Event> events;
  {
    std::lock_guard lock(events_mutex_);
    events.swap(events_);
  }
  {
    std::lock_guard lock(edge_mutex_);
    for (Event& e : events) {
      switch (e.kind) {
        case Event::Kind::kConnected: handle(edge_.on_connected(now_s)); break;
        case Event::Kind::kLost: edge_.on_connection_lost(now_s); break;
        case Event::Kind::kMessage: handle(edge_.on_message(e.topic, e.payload, now_s)); break;
      }
      if (reconnect_) break;  // what came after belongs to the session that ends
    }
  }
  if (reconnect_) {
    reconnect_ = false;
    logger_->info("sparkplug: the primary host {} went offline: NDEATH, then a new connection",
                  settings_.options.primary_host_id);
    client_->stop();
    {
      std::lock_guard lock(events_mutex_);
      events_.clear();
    }
    client_ = make_client();
    std::string error;
    if (!client_->start(&error)) {
      logger_->error("sparkplug: the MQTT client did not start again: {}", error);
      client_.reset();
    }
  }
}

}  // namespace catenary::daemon
