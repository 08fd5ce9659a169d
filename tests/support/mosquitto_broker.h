// Test support: a real mosquitto broker on a loopback port and a throw-away PKI. The observer
// (mqtt_observer.h), the temporary directory (temp_dir.h) and the skip-or-fail rule for a
// missing broker (require.h) come with it.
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

#include "eventually.h"
#include "mqtt_observer.h"
#include "require.h"
#include "temp_dir.h"

namespace catenary::test {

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
  // The dynamic security plugin's JSON (clients, groups, roles, defaultACLAccess,
  // anonymousGroup); empty: not loaded. Unlike acl_file, whose rules mosquitto 2.0 never
  // applies to a SUBSCRIBE, it can refuse a subscription (SUBACK 0x87).
  std::string dynamic_security;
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
  // The dynamic security plugin: $CATENARY_MOSQUITTO_DYNSEC, else Debian's path.
  static std::string dynamic_security_plugin();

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

}  // namespace catenary::test

// Skips the test without a broker binary; fails it under CI=true (require.h).
#define SKIP_WITHOUT_BROKER()                                                            \
  CATENARY_REQUIRE(::catenary::test::MosquittoBroker::available(),                       \
                   "the mosquitto broker (apt-get install mosquitto, or set CATENARY_MOSQUITTO)")
