// The Sparkplug B edge node session of catenaryd (docs/sparkplug.md, "The edge node"): one
// edge node with one device per hoist. A state machine with no socket and no clock: the
// caller (the daemon's MQTT side) connects with what prepare_connect() returns, reports the
// connection and every message on the subscriptions, passes the pipeline's metric updates
// and the time, and publishes the returned publications in order.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "catenary/sparkplug/metric_tree.h"
#include "catenary/sparkplug/payload.h"

namespace catenary::sparkplug {

struct EdgeNodeOptions {
  std::string group_id;         // e.g. the site
  std::string edge_node_id;     // e.g. catenaryd-<hoist>
  std::string device_id;        // the hoist id
  std::string primary_host_id;  // "": publish without waiting for a host application
  std::string command_by = "sparkplug";  // the "by" of the native commands from DCMD
};

// How the connection must be made (Sparkplug 3.0, "Edge Node Session Establishment"): MQTT 5
// with Clean Start and a session expiry of 0, the NDEATH of prepare_connect() as the will
// (QoS 1, not retained), subscriptions at QoS 1, births and data at QoS 0 without retain, and
// an intentional disconnect after disconnect()'s NDEATH with reason code 0x04 ("Disconnect
// with Will Message"). The daemon's native connection (a persistent session) cannot be
// shared: the edge node needs a client of its own.
struct MqttRequirements {
  int protocol_version = 5;
  bool clean_start = true;
  std::uint32_t session_expiry_s = 0;
  int will_qos = 1;
  bool will_retain = false;
  int subscribe_qos = 1;
  int publish_qos = 0;
  std::uint8_t disconnect_reason_code = 0x04;
};

struct Publication {
  std::string topic;
  std::string payload;                   // protobuf bytes (Sparkplug B)
  int qos = 0;
  bool retain = false;
  // A store-and-forward record this publication carries: once the client has accepted the
  // publication, the caller removes it from the store (ForwardStore::remove).
  std::optional<std::uint64_t> stored_id;
};

struct Subscription {
  std::string topic;
  int qos = 1;
};

// What to connect with: the will (NDEATH) of this connection and its bdSeq.
struct ConnectPlan {
  std::uint8_t bd_seq = 0;
  Publication will;
};

// A command in the pipeline's native form (docs/daemon.md, "Commands"): name "alarm/ack",
// "alarm/shelve" or "alarm/unshelve", payload {"alarm": "<type>/<subject>", "by": ...,
// "duration_s": ...}, for the same path as cmd/alarm/... messages.
struct NativeCommand {
  std::string name;
  std::string payload;
};

struct EdgeOutput {
  std::vector<Publication> publications;  // publish in this order
  std::vector<NativeCommand> commands;
  // The primary host went offline: publish the publications (an NDEATH), disconnect, then
  // connect anew (prepare_connect() again).
  bool disconnect = false;
  std::vector<std::string> problems;      // bad commands, stale STATE messages, ... (for the log)
};

// Where DDATA goes while the primary host is offline or the connection is down: the caller's
// durable queue (the daemon: its outbox). Records are opaque bytes (a Sparkplug payload with
// metric names, written by the edge node). Ids increase in append order.
class ForwardStore {
 public:
  struct Record {
    std::uint64_t id = 0;
    std::string bytes;
  };
  virtual ~ForwardStore() = default;
  // Keeps `record` (durably, for a durable store) before it returns true; false when it
  // cannot (full, disk error): the record is lost and counted.
  virtual bool append(const std::string& record) = 0;
  // Every record kept, oldest first.
  virtual std::vector<Record> pending() const = 0;
  virtual void remove(std::uint64_t id) = 0;
};

// A ForwardStore in memory of at most max_records (for tests and for a daemon without a
// state directory): a full store refuses new records, so the oldest history is kept.
class MemoryForwardStore final : public ForwardStore {
 public:
  explicit MemoryForwardStore(size_t max_records) : max_records_(max_records) {}
  bool append(const std::string& record) override;
  std::vector<Record> pending() const override;
  void remove(std::uint64_t id) override;
  size_t size() const { return records_.size(); }

 private:
  size_t max_records_;
  std::uint64_t next_id_ = 1;
  std::deque<Record> records_;
};

enum class SessionState {
  kDisconnected,    // no connection
  kWaitingForHost,  // connected, no births until the primary host's STATE says online
  kOnline,          // births published: DDATA goes out
};

struct EdgeCounters {
  std::uint64_t births = 0;          // NBIRTH + DBIRTH pairs
  std::uint64_t rebirths = 0;        // of those, on a Node Control/Rebirth request
  std::uint64_t data_messages = 0;   // live DDATA
  std::uint64_t metrics_sent = 0;    // in live DDATA
  std::uint64_t stored = 0;          // records appended to the store
  std::uint64_t store_refused = 0;   // records the store refused (lost)
  std::uint64_t forwarded = 0;       // historical DDATA published from the store
  std::uint64_t commands = 0;        // native commands given out
  std::uint64_t bad_commands = 0;    // NCMD/DCMD metrics refused
  std::uint64_t stale_states = 0;    // STATE messages older than the last one, ignored
};

class EdgeNode {
 public:
  // `last_bd_seq`: the bdSeq of the previous connection as the caller kept it across
  // restarts (nullopt on the very first start: the first connection then uses 0). `store`
  // (may be null) is used only with a primary host; it outlives the edge node.
  EdgeNode(EdgeNodeOptions options, Catalogue catalogue, std::optional<std::uint8_t> last_bd_seq,
           ForwardStore* store = nullptr);

  static MqttRequirements mqtt_requirements() { return {}; }

  // Before every MQTT CONNECT: the next bdSeq (+1 modulo 256) and the will carrying it. The
  // caller saves bd_seq() (e.g. in its state directory) before it connects.
  ConnectPlan prepare_connect(double now_s);
  std::optional<std::uint8_t> bd_seq() const { return bd_seq_; }

  // NCMD and DCMD of this node and device, and the primary host's STATE when configured.
  std::vector<Subscription> subscriptions() const;

  // The connection is up and subscribed: the births now, or nothing until the primary host
  // is online.
  EdgeOutput on_connected(double now_s);
  void on_connection_lost(double now_s);
  // A message on one of the subscriptions: Node Control/Rebirth, the alarm commands of the
  // DCMD, the primary host's STATE.
  EdgeOutput on_message(std::string_view topic, std::string_view payload, double now_s);
  // New values from the pipeline: one DDATA of the changed metrics (report by exception,
  // in time order) while online; with a primary host and a store, kept in the store while
  // not online and published with is_historical when the host is back.
  EdgeOutput update(const std::vector<MetricUpdate>& updates, double now_s);
  // An intentional disconnect: the NDEATH to publish (QoS 1: wait for its acknowledgement),
  // then disconnect with reason code 0x04.
  EdgeOutput disconnect(double now_s);
  // A new configuration: the values are carried over by name and, while online, the new
  // catalogue is announced by a new NBIRTH and DBIRTH.
  EdgeOutput replace_catalogue(Catalogue catalogue, double now_s);

  SessionState state() const { return state_; }
  const Catalogue& catalogue() const { return catalogue_; }
  const EdgeCounters& counters() const { return counters_; }
  // The alias of bdSeq in the NBIRTH (after every device metric's).
  std::uint64_t bd_seq_alias() const { return catalogue_.size() + 1; }

 private:
  struct Current {
    Value value;
    std::uint64_t timestamp_ms = 0;
  };
  void births(double now_s, EdgeOutput& out);
  void forward_stored(double now_s, EdgeOutput& out);
  Publication ddata(std::vector<Metric> metrics, double now_s, std::optional<std::uint64_t> stored_id);
  std::uint64_t next_seq();
  void on_state(std::string_view payload, double now_s, EdgeOutput& out);
  void on_ncmd(std::string_view payload, double now_s, EdgeOutput& out);
  void on_dcmd(std::string_view payload, EdgeOutput& out);
  Publication ndeath(double now_s) const;
  bool store_and_forward() const { return store_ && !options_.primary_host_id.empty(); }
  void reset_values();

  EdgeNodeOptions options_;
  Catalogue catalogue_;
  ForwardStore* store_;
  std::optional<std::uint8_t> bd_seq_;
  SessionState state_ = SessionState::kDisconnected;
  bool connected_ = false;
  bool forwarded_this_session_ = false;
  std::optional<std::uint64_t> host_state_ms_;  // timestamp of the newest STATE accepted
  std::uint8_t seq_ = 0;                        // the next message's seq
  std::vector<Current> current_;                // latest value of each metric
  std::vector<Value> sent_;                     // last value sent (or stored) per metric
  EdgeCounters counters_;
};

}  // namespace catenary::sparkplug
