// Test support: an MQTT 5 client on plain libmosquitto, independent of the code under test
// (no catenary::mqtt here), that watches and talks to the broker the way another site client
// would: a subscriber, a publisher, a SCADA session (fixed id, clean start false, session
// expiry), a slow reader (a receive maximum and a delay per message).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct mosquitto;

namespace catenary::test {

// How the observer authenticates; all optional. ca_file set: TLS.
struct ObserverAuth {
  std::string username, password;
  std::string ca_file, cert_file, key_file;
};

struct ObserverOptions {
  std::string client_id;
  bool clean_start = true;
  std::uint32_t session_expiry_s = 0;
  int receive_maximum = 0;                   // 0: the default (65535)
  std::chrono::milliseconds per_message{0};  // sleep in on_message: a slow reader
  std::vector<std::string> subscribe;        // at QoS 1 on connect when no session is present
  ObserverAuth auth;
  int keepalive_s = 30;
};

// ObserverOptions for `client_id`, optionally with a user name and password.
ObserverOptions observer(const std::string& client_id, const std::string& username = "",
                         const std::string& password = "");

// Connects in the constructor (a TCP connect on loopback: refused at once when the broker is
// down) and runs libmosquitto's loop thread. It does not reconnect: tests make a new one (same
// client id, clean start false: the session resumes) after an outage, as a site client would.
class TestObserver {
 public:
  struct Received {
    std::string topic, payload;
    int qos = 0;
    bool retain = false;
  };
  TestObserver(int port, ObserverOptions options);
  // A plain subscriber/publisher: clean start, keepalive 10 s.
  TestObserver(int port, std::string client_id, ObserverAuth auth = {});
  ~TestObserver();
  TestObserver(const TestObserver&) = delete;
  TestObserver& operator=(const TestObserver&) = delete;

  // A clean DISCONNECT (a session stays for session_expiry_s); what was received stays
  // readable. The destructor does it too.
  void close();

  bool connected() const;  // now
  bool connected(std::chrono::milliseconds timeout);  // waits up to `timeout`
  std::optional<int> connack() const;  // the CONNACK reason code, once there
  bool session_present() const;
  // True once every ObserverOptions::subscribe filter was acknowledged (or the session was
  // resumed), waiting up to `timeout`.
  bool wait_ready(std::chrono::milliseconds timeout);

  // Subscribes and waits for the SUBACK (bounded); true when the broker granted it.
  bool subscribe(const std::string& filter, int qos = 1);
  // Publishes and, for QoS>0, waits for the acknowledgement: its MQTT 5 reason code; 0 for
  // QoS 0; -1 when it could not be sent or no answer came within `timeout`.
  int publish(const std::string& topic, const std::string& payload, int qos = 1,
              bool retain = false,
              std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

  // Waits until a message satisfying `pred` has been received; returns it.
  std::optional<Received> wait_for(const std::function<bool(const Received&)>& pred,
                                   std::chrono::milliseconds timeout);
  std::optional<Received> wait_for_topic(const std::string& topic,
                                         std::chrono::milliseconds timeout);
  std::vector<Received> received() const;
  std::size_t count(const std::string& topic) const;

 private:
  ObserverOptions o_;
  mosquitto* m_ = nullptr;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool connected_ = false;
  bool session_present_ = false;
  std::optional<int> connack_rc_;
  std::size_t subacks_ = 0;                 // for ObserverOptions::subscribe
  std::map<int, int> suback_reasons_;       // mid -> first reason code
  std::map<int, int> pub_reasons_;          // mid -> reason code
  std::vector<Received> received_;
};

// The retained message on `topic` now (a fresh observer subscribes to it), or nullopt.
std::optional<std::string> retained_payload(int port, const std::string& topic,
                                            std::chrono::milliseconds timeout,
                                            const ObserverAuth& auth = {});

}  // namespace catenary::test
