// The Sparkplug B edge node as an output of the daemon (docs/sparkplug.md, "The edge node in
// catenaryd"): sparkplug::EdgeNode over an MQTT connection of its own (MQTT 5, Clean Start,
// session expiry 0, the NDEATH will of each CONNECT carrying its bdSeq), the bdSeq kept in
// the state directory, DDATA kept in a durable forward store while the primary host is away,
// and the DCMD alarm commands handed to the pipeline's command path.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "catenary/mqtt/client.h"
#include "catenary/service/output.h"
#include "catenary/sparkplug/config.h"
#include "catenary/sparkplug/edge_node.h"
#include "catenary/sparkplug/metric_tree.h"

namespace spdlog {
class logger;
}

namespace catenary::daemon {

// The bdSeq of the last CONNECT, kept in <state_dir>/sparkplug.json as {"bd_seq": <0..255>}
// (written to a temporary file, synced and renamed before the CONNECT that uses it).
std::optional<std::uint8_t> load_bd_seq(const std::string& state_dir, std::string* warning);
bool save_bd_seq(const std::string& state_dir, std::uint8_t bd_seq, std::string* error);

// A durable sparkplug::ForwardStore: one file per record in <state_dir>/sparkplug-forward/,
// named by its zero-padded id, written to a temporary name, synced and renamed; at most
// max_records (a full store refuses new records: the oldest history is kept).
class FileForwardStore final : public sparkplug::ForwardStore {
 public:
  FileForwardStore(std::string dir, std::size_t max_records);
  bool append(const std::string& record) override;
  std::vector<Record> pending() const override;
  void remove(std::uint64_t id) override;
  std::size_t size() const { return ids_.size(); }
  // Files that could not be read back when the store was opened or read (for the log).
  std::vector<std::string> take_warnings();

 private:
  std::string path_of(std::uint64_t id) const;
  std::string dir_;
  std::size_t max_records_;
  std::deque<std::uint64_t> ids_;
  std::uint64_t next_id_ = 1;
  mutable std::vector<std::string> warnings_;
};

struct SparkplugOutputSettings {
  sparkplug::SparkplugOptions options;  // valid (config::read_daemon_config checked them)
  sparkplug::CatalogueSpec catalogue;
  mqtt::Options client;                 // the broker's host, port, TLS, credentials
  std::string state_dir;
  std::size_t max_forward_records = 100000;
};

class SparkplugOutput final : public service::Output {
 public:
  // Opens the forward store and reads the saved bdSeq; the connection starts with start().
  SparkplugOutput(SparkplugOutputSettings settings, std::shared_ptr<spdlog::logger> logger);
  ~SparkplugOutput() override;

  // Starts the edge node's MQTT client (it connects in the background). False with `error`
  // when the client refuses its options.
  bool start(std::string* error);
  // An intentional disconnect: the NDEATH of this connection (QoS 1, acknowledged), then a
  // clean DISCONNECT. Idempotent.
  void stop();

  std::string_view name() const override { return "sparkplug"; }
  void consume(const std::vector<wire::OutMessage>& messages, double now_s,
               std::vector<wire::OutMessage>& more) override;
  std::vector<service::InboundCommand> take_commands() override;
  void tick(double now_s, std::vector<wire::OutMessage>& more) override;

  const sparkplug::EdgeCounters& counters() const { return edge_.counters(); }
  bool connected() const { return client_ && client_->connected(); }

 private:
  struct Event {
    enum class Kind { kConnected, kLost, kMessage } kind;
    std::string topic;
    std::string payload;
  };
  mqtt::Options client_options() const;
  std::unique_ptr<mqtt::MqttClient> make_client();
  std::optional<mqtt::Will> before_connect();
  void push(Event e);
  void handle(sparkplug::EdgeOutput out);
  void publish(const sparkplug::Publication& p);

  SparkplugOutputSettings settings_;
  std::shared_ptr<spdlog::logger> logger_;
  FileForwardStore store_;
  std::mutex edge_mutex_;  // the edge node: the main thread and before_connect (network thread)
  sparkplug::EdgeNode edge_;
  std::mutex events_mutex_;
  std::vector<Event> events_;  // from the network thread, handled in order by tick()
  std::vector<service::InboundCommand> commands_;
  bool reconnect_ = false;
  std::uint64_t map_problems_ = 0;
  std::unique_ptr<mqtt::MqttClient> client_;  // last: its network thread uses the above
};

}  // namespace catenary::daemon
