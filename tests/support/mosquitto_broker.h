// Test support: a real mosquitto broker on a loopback port, a throw-away PKI, and a small
// independent MQTT observer (plain libmosquitto, not the code under test).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

struct mosquitto;

namespace catenary::test {

// A unique temporary directory, removed with everything in it by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "catenary-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Runs argv[0] (found on PATH) with its output to `log_file`; returns the exit status
// (-1 when it could not be started or was killed).
int run_command(const std::vector<std::string>& argv, const std::string& log_file);

// A free TCP port on 127.0.0.1 right now (bind to port 0, read it, close).
int pick_free_port();

// True once 127.0.0.1:port accepts a TCP connection, polling until `timeout`.
bool wait_for_port(int port, std::chrono::milliseconds timeout);

// A test CA, a server certificate for localhost / 127.0.0.1 and a client certificate, made
// with the openssl command line in `dir` (EC P-256 keys: fast).
struct TestPki {
  std::string ca_file, ca_key;
  std::string server_cert, server_key;
  std::string client_cert, client_key;
};
// nullopt with `error` (the openssl output) when a command failed.
std::optional<TestPki> make_test_pki(const std::string& dir, const std::string& name,
                                     std::string* error);

struct BrokerOptions {
  bool allow_anonymous = true;
  std::vector<std::pair<std::string, std::string>> users;  // password_file entries
  std::string acl;  // acl_file content ("user NAME" / "topic readwrite a/#"); empty: none
  struct Tls {
    std::string ca_file, cert_file, key_file;
    bool require_certificate = false;
  };
  std::optional<Tls> tls;
  bool persistence = false;   // sessions survive a stop() + start() (saved on SIGTERM)
  std::string extra_config;   // appended verbatim, e.g. "message_size_limit 100\n"
};

// mosquitto -c CONF, listening on 127.0.0.1 only, on a port chosen when constructed. Not
// started by the constructor; stopped (and its directory removed) by the destructor.
class MosquittoBroker {
 public:
  static constexpr const char* kDefaultBinary = "/usr/sbin/mosquitto";
  // The binary: $CATENARY_MOSQUITTO, else kDefaultBinary. False if it is not there.
  static bool available();

  explicit MosquittoBroker(BrokerOptions options = {});
  ~MosquittoBroker();
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  // Writes the configuration, starts the broker and waits until the port accepts
  // connections. The first start() picks another port if this one turns out taken;
  // later ones (a restart) keep the port, retrying while it is still in use.
  bool start(std::string* error = nullptr);
  bool stop();     // SIGTERM (a clean shutdown, persistence saved), wait for exit
  void kill();     // SIGKILL, wait for exit
  void freeze();   // SIGSTOP: the process stays, the sockets go silent
  void thaw();     // SIGCONT
  // stop() falls back to SIGKILL after 5 s (a loaded machine can take that long to let the
  // broker exit); either way it is stopped, so the restart goes on.
  bool restart(std::string* error = nullptr) {
    stop();
    return start(error);
  }

  bool running() const { return pid_ > 0; }
  int port() const { return port_; }
  const std::string& dir() const { return dir_.path(); }
  std::string log() const;  // the broker's log so far, for failure messages

 private:
  bool write_config(std::string* error);
  bool wait_exit(std::chrono::milliseconds timeout);

  BrokerOptions options_;
  TempDir dir_;
  int port_;
  pid_t pid_ = -1;
  bool frozen_ = false;
  bool started_once_ = false;
  bool config_written_ = false;
};

// How the observer authenticates; all optional.
struct ObserverAuth {
  std::string username, password;
  std::string ca_file, cert_file, key_file;
};

// A minimal subscriber / publisher on plain libmosquitto with loop_start: it does not
// reconnect, so create it after the broker is (back) up.
class TestObserver {
 public:
  struct Received {
    std::string topic, payload;
    int qos;
    bool retain;
  };
  TestObserver(int port, std::string client_id, ObserverAuth auth = {});
  ~TestObserver();
  TestObserver(const TestObserver&) = delete;
  TestObserver& operator=(const TestObserver&) = delete;

  bool connected(std::chrono::milliseconds timeout);
  // Subscribes and waits for the SUBACK (bounded).
  bool subscribe(const std::string& filter, int qos = 1);
  // Publishes and, for QoS>0, waits for the acknowledgement; the MQTT 5 reason code or -1.
  int publish(const std::string& topic, const std::string& payload, int qos = 1,
              bool retain = false);
  // Waits until a message satisfying `pred` has been received; returns it.
  std::optional<Received> wait_for(const std::function<bool(const Received&)>& pred,
                                   std::chrono::milliseconds timeout);
  std::optional<Received> wait_for_topic(const std::string& topic,
                                         std::chrono::milliseconds timeout);
  std::vector<Received> received() const;

 private:
  mosquitto* m_ = nullptr;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool connected_ = false;
  std::vector<int> acked_mids_;
  std::vector<int> suback_mids_;
  std::vector<std::pair<int, int>> pub_reasons_;
  std::vector<Received> received_;
};

// The retained message on `topic` now (subscribes with a fresh observer), or nullopt.
std::optional<std::string> retained_payload(int port, const std::string& topic,
                                            std::chrono::milliseconds timeout,
                                            const ObserverAuth& auth = {});

// Polls `pred` every 10 ms until it is true or `timeout` passes.
bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

}  // namespace catenary::test
