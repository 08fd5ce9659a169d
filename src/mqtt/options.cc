// Options::validate(): every option of the adapter checked in one place, one problem a line.
#include <mosquitto.h>

#include <fstream>
#include <string>
#include <vector>

#include "catenary/mqtt/client.h"

namespace catenary::mqtt {

namespace {

bool readable(const std::string& file) {
  std::ifstream in(file);
  return static_cast<bool>(in);
}

void check_topic_filter(const std::string& name, const std::string& filter,
                        std::vector<std::string>& problems) {
  if (filter.empty()) {
    problems.push_back(name + ": must not be empty");
  } else if (mosquitto_sub_topic_check2(filter.c_str(), filter.size()) != MOSQ_ERR_SUCCESS) {
    problems.push_back(name + ": \"" + filter +
                       "\" is not a valid topic filter (+ and # must fill a whole level, # "
                       "only last)");
  }
}

}  // namespace

bool Options::validate(std::string* error) const {
  std::vector<std::string> p;
  auto range = [&](const char* name, long long v, long long lo, long long hi) {
    if (v < lo || v > hi)
      p.push_back(std::string(name) + ": must be in " + std::to_string(lo) + ".." +
                  std::to_string(hi) + ", found " + std::to_string(v));
  };
  if (host.empty()) p.push_back("host: must not be empty");
  range("port", port, 1, 65535);
  if (client_id.empty())
    p.push_back("client_id: must not be empty (a fixed id keeps the session across reconnects)");
  else if (client_id.size() > 65535 ||
           mosquitto_validate_utf8(client_id.c_str(), static_cast<int>(client_id.size())) !=
               MOSQ_ERR_SUCCESS)
    p.push_back("client_id: must be valid UTF-8 of at most 65535 bytes");
  range("keepalive_s", keepalive_s, 5, 65535);
  range("connect_timeout_s", connect_timeout_s, 1, 3600);
  if (!password.empty() && username.empty())
    p.push_back("password: is set but username is empty");
  if (tls.enabled) {
    if (tls.ca_file.empty() && tls.ca_dir.empty())
      p.push_back("tls.ca_file: one of tls.ca_file and tls.ca_dir is required");
    if (!tls.ca_file.empty() && !readable(tls.ca_file))
      p.push_back("tls.ca_file: cannot read " + tls.ca_file);
    if (tls.cert_file.empty() != tls.key_file.empty())
      p.push_back(std::string(tls.cert_file.empty() ? "tls.cert_file" : "tls.key_file") +
                  ": tls.cert_file and tls.key_file go together");
    if (!tls.cert_file.empty() && !readable(tls.cert_file))
      p.push_back("tls.cert_file: cannot read " + tls.cert_file);
    if (!tls.key_file.empty() && !readable(tls.key_file))
      p.push_back("tls.key_file: cannot read " + tls.key_file);
  } else if (!tls.ca_file.empty() || !tls.ca_dir.empty() || !tls.cert_file.empty() ||
             tls.insecure_skip_verify) {
    p.push_back("tls.enabled: is false but other tls options are set");
  }
  if (will) {
    if (will->topic.empty())
      p.push_back("will.topic: must not be empty");
    else if (mosquitto_pub_topic_check2(will->topic.c_str(), will->topic.size()) !=
             MOSQ_ERR_SUCCESS)
      p.push_back("will.topic: \"" + will->topic + "\" is not a valid topic (no + or #)");
    range("will.qos", will->qos, 0, 2);
  } else if (!online_payload.empty()) {
    p.push_back("online_payload: needs a will (its topic is the status topic)");
  }
  if (!(backoff.min_s > 0) || backoff.min_s > 3600)
    p.push_back("backoff.min_s: must be in (0, 3600], found " + std::to_string(backoff.min_s));
  if (!(backoff.max_s >= backoff.min_s) || backoff.max_s > 86400)
    p.push_back("backoff.max_s: must be in [backoff.min_s, 86400], found " +
                std::to_string(backoff.max_s));
  if (!(backoff.jitter >= 0 && backoff.jitter < 1))
    p.push_back("backoff.jitter: must be in [0, 1), found " + std::to_string(backoff.jitter));
  range("max_inflight", max_inflight, 1, 65535);
  for (std::size_t i = 0; i < subscriptions.size(); ++i) {
    const std::string name = "subscriptions[" + std::to_string(i) + "]";
    check_topic_filter(name + ".filter", subscriptions[i].filter, p);
    range((name + ".qos").c_str(), subscriptions[i].qos, 0, 2);
    range((name + ".retain_handling").c_str(), static_cast<int>(subscriptions[i].retain_handling),
          0, 2);
  }
  // MQTT's largest packet: a remaining length of at most 268435455 bytes (4-byte varint).
  constexpr std::size_t kMaxPacketBytes = 268435455;
  if (max_payload_bytes == 0) p.push_back("max_payload_bytes: must be > 0");
  if (packet_overhead_bytes < 16 || packet_overhead_bytes > (1u << 20))
    p.push_back("packet_overhead_bytes: must be in 16..1048576, found " +
                std::to_string(packet_overhead_bytes));
  else if (max_payload_bytes > kMaxPacketBytes - packet_overhead_bytes)
    p.push_back("max_payload_bytes: with packet_overhead_bytes " +
                std::to_string(packet_overhead_bytes) + " must be at most " +
                std::to_string(kMaxPacketBytes - packet_overhead_bytes) +
                " (the MQTT packet limit), found " + std::to_string(max_payload_bytes));
  if (inbox_capacity == 0) p.push_back("inbox_capacity: must be > 0");
  if (inbox_max_bytes < max_payload_bytes)
    p.push_back("inbox_max_bytes: must be at least max_payload_bytes (" +
                std::to_string(max_payload_bytes) + "), found " + std::to_string(inbox_max_bytes));
  if (!(stable_connection_s >= 0 && stable_connection_s <= 3600))
    p.push_back("stable_connection_s: must be in [0, 3600], found " +
                std::to_string(stable_connection_s));
  range("outage_log_interval_s", outage_log_interval_s, 1, 86400);
  range("loop_timeout_ms", loop_timeout_ms, 1, 10000);
  range("read_interval_ms", read_interval_ms, 0, 1000);
  range("stop_timeout_ms", stop_timeout_ms, 0, 60000);
  if (p.empty()) return true;
  if (error) {
    error->clear();
    for (const auto& line : p) *error += line + "\n";
  }
  return false;
}

}  // namespace catenary::mqtt
