#include "mosquitto_broker.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <mosquitto.h>
#include <mqtt_protocol.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "text_file.h"

extern char** environ;

namespace catenary::test {

namespace {

using Clock = std::chrono::steady_clock;

std::string binary() {
  const char* env = std::getenv("CATENARY_MOSQUITTO");
  return env && *env ? env : MosquittoBroker::kDefaultBinary;
}

// posix_spawnp with stdout and stderr appended to `log_file`; the child's pid or -1.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log_file) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0600);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

struct LibInit {
  LibInit() { mosquitto_lib_init(); }
};
void ensure_lib() { static LibInit init; }

}  // namespace

TempDir::TempDir(const std::string& prefix) {
  std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr)
    throw std::runtime_error("mkdtemp " + tmpl + ": " + std::strerror(errno));
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

int run_command(const std::vector<std::string>& argv, const std::string& log_file) {
  const pid_t pid = spawn(argv, log_file);
  if (pid < 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int pick_free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  int port = -1;
  socklen_t len = sizeof addr;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    port = ntohs(addr.sin_port);
  close(fd);
  return port;
}

bool wait_for_port(int port, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  do {
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<uint16_t>(port));
    const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    close(fd);
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (Clock::now() < deadline);
  return false;
}

std::optional<TestPki> make_test_pki(const std::string& dir, const std::string& name,
                                     std::string* error) {
  const std::string p = dir + "/" + name;
  const std::string log = p + "-openssl.log";
  TestPki pki{p + "-ca.crt", p + "-ca.key", p + "-server.crt", p + "-server.key",
              p + "-client.crt", p + "-client.key"};
  const std::string ext = p + "-server.ext";
  if (!write_text(ext, "subjectAltName=DNS:localhost,IP:127.0.0.1\n")) return std::nullopt;
  const std::vector<std::string> ec = {"-newkey", "ec", "-pkeyopt",
                                       "ec_paramgen_curve:prime256v1", "-nodes"};
  auto req = [&](std::vector<std::string> head, std::vector<std::string> tail) {
    head.insert(head.end(), ec.begin(), ec.end());
    head.insert(head.end(), tail.begin(), tail.end());
    return head;
  };
  const std::vector<std::vector<std::string>> commands = {
      req({"openssl", "req", "-x509"}, {"-keyout", pki.ca_key, "-out", pki.ca_file, "-days",
                                        "2", "-subj", "/CN=" + name + " test CA"}),
      req({"openssl", "req"}, {"-keyout", pki.server_key, "-out", p + "-server.csr", "-subj",
                               "/CN=localhost"}),
      {"openssl", "x509", "-req", "-in", p + "-server.csr", "-CA", pki.ca_file, "-CAkey",
       pki.ca_key, "-CAcreateserial", "-out", pki.server_cert, "-days", "2", "-extfile", ext},
      req({"openssl", "req"}, {"-keyout", pki.client_key, "-out", p + "-client.csr", "-subj",
                               "/CN=catenaryd-test-client"}),
      {"openssl", "x509", "-req", "-in", p + "-client.csr", "-CA", pki.ca_file, "-CAkey",
       pki.ca_key, "-CAcreateserial", "-out", pki.client_cert, "-days", "2"},
  };
  for (const auto& c : commands) {
    if (run_command(c, log) != 0) {
      if (error) *error = "openssl failed: " + read_text(log);
      return std::nullopt;
    }
  }
  return pki;
}

bool MosquittoBroker::available() { return access(binary().c_str(), X_OK) == 0; }

MosquittoBroker::MosquittoBroker(BrokerOptions options)
    : options_(std::move(options)), dir_("catenary-broker"), port_(pick_free_port()) {}

MosquittoBroker::~MosquittoBroker() {
  if (pid_ > 0) {
    if (frozen_) thaw();
    ::kill(pid_, SIGTERM);
    if (!wait_exit(std::chrono::seconds(3))) kill();
  }
}

bool MosquittoBroker::write_config(std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  std::ostringstream c;
  c << "listener " << port_ << " 127.0.0.1\n";
  c << "allow_anonymous " << (options_.allow_anonymous ? "true" : "false") << "\n";
  // Running as root, mosquitto would drop to user mosquitto and lose access to our files.
  if (geteuid() == 0) c << "user root\n";
  c << "log_dest file " << dir_.file("mosquitto.log") << "\n";
  c << "log_type error\nlog_type warning\nlog_type notice\nlog_type information\n";
  c << "log_timestamp_format %H:%M:%S\n";
  if (!options_.users.empty() && !config_written_) {
    const std::string pw = dir_.file("passwd");
    if (!write_text(pw, "")) return fail("cannot write " + pw);
    for (const auto& [user, password] : options_.users)
      if (run_command({"mosquitto_passwd", "-b", pw, user, password}, dir_.file("passwd.log")) !=
          0)
        return fail("mosquitto_passwd failed: " + read_text(dir_.file("passwd.log")));
  }
  if (!options_.users.empty()) c << "password_file " << dir_.file("passwd") << "\n";
  if (!options_.acl.empty()) {
    if (!write_text(dir_.file("acl"), options_.acl)) return fail("cannot write the acl file");
    c << "acl_file " << dir_.file("acl") << "\n";
  }
  if (options_.tls) {
    c << "cafile " << options_.tls->ca_file << "\n";
    c << "certfile " << options_.tls->cert_file << "\n";
    c << "keyfile " << options_.tls->key_file << "\n";
    c << "require_certificate " << (options_.tls->require_certificate ? "true" : "false")
      << "\n";
  }
  if (options_.persistence) {
    c << "persistence true\n";
    c << "persistence_location " << dir_.path() << "/\n";
  }
  c << options_.extra_config;
  if (!write_text(dir_.file("mosquitto.conf"), c.str())) return fail("cannot write the config");
  config_written_ = true;
  return true;
}

bool MosquittoBroker::start(std::string* error) {
  if (pid_ > 0) return true;
  // A fresh port may be taken by someone else between pick and bind: pick another. A
  // restart keeps its port and waits for it instead.
  const int tries = started_once_ ? 50 : 5;
  std::string last;
  for (int attempt = 0; attempt < tries; ++attempt) {
    if (port_ <= 0) port_ = pick_free_port();
    if (!write_config(error)) return false;
    const pid_t pid = spawn({binary(), "-c", dir_.file("mosquitto.conf")}, dir_.file("stderr.log"));
    if (pid < 0) {
      if (error) *error = "cannot start " + binary();
      return false;
    }
    pid_ = pid;
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    bool exited = false;
    while (Clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited = true;
        pid_ = -1;
        break;
      }
      if (wait_for_port(port_, std::chrono::milliseconds(1))) {
        started_once_ = true;
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!exited) {
      kill();
      if (error) *error = "mosquitto did not listen on port " + std::to_string(port_) + ": " + log();
      return false;
    }
    last = log();
    if (last.find("Address already in use") == std::string::npos) break;
    if (started_once_)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    else
      port_ = -1;
  }
  if (error) *error = "mosquitto exited at start: " + last;
  return false;
}

bool MosquittoBroker::wait_exit(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (pid_ > 0) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_ || (r < 0 && errno == ECHILD)) {
      pid_ = -1;
      frozen_ = false;
      return true;
    }
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

bool MosquittoBroker::stop() {
  if (pid_ <= 0) return true;
  if (frozen_) thaw();
  ::kill(pid_, SIGTERM);
  if (wait_exit(std::chrono::seconds(5))) return true;
  kill();
  return false;
}

void MosquittoBroker::kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  wait_exit(std::chrono::seconds(5));
}

void MosquittoBroker::freeze() {
  if (pid_ > 0 && ::kill(pid_, SIGSTOP) == 0) frozen_ = true;
}

void MosquittoBroker::thaw() {
  if (pid_ > 0 && ::kill(pid_, SIGCONT) == 0) frozen_ = false;
}

std::string MosquittoBroker::log() const {
  return read_text(dir_.file("mosquitto.log")) + read_text(dir_.file("stderr.log"));
}

// --- TestObserver -----------------------------------------------------------------------

TestObserver::TestObserver(int port, std::string client_id, ObserverAuth auth) {
  ensure_lib();
  m_ = mosquitto_new(client_id.c_str(), true, this);
  mosquitto_int_option(m_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  if (!auth.username.empty())
    mosquitto_username_pw_set(m_, auth.username.c_str(), auth.password.c_str());
  if (!auth.ca_file.empty())
    mosquitto_tls_set(m_, auth.ca_file.c_str(), nullptr,
                      auth.cert_file.empty() ? nullptr : auth.cert_file.c_str(),
                      auth.key_file.empty() ? nullptr : auth.key_file.c_str(), nullptr);
  mosquitto_connect_v5_callback_set(
      m_, [](mosquitto*, void* obj, int rc, int, const mosquitto_property*) {
        auto* self = static_cast<TestObserver*>(obj);
        std::lock_guard lock(self->mu_);
        self->connected_ = rc == 0;
        self->cv_.notify_all();
      });
  mosquitto_publish_v5_callback_set(
      m_, [](mosquitto*, void* obj, int mid, int reason, const mosquitto_property*) {
        auto* self = static_cast<TestObserver*>(obj);
        std::lock_guard lock(self->mu_);
        self->pub_reasons_.emplace_back(mid, reason);
        self->cv_.notify_all();
      });
  mosquitto_subscribe_v5_callback_set(
      m_, [](mosquitto*, void* obj, int mid, int, const int*, const mosquitto_property*) {
        auto* self = static_cast<TestObserver*>(obj);
        std::lock_guard lock(self->mu_);
        self->suback_mids_.push_back(mid);
        self->cv_.notify_all();
      });
  mosquitto_message_v5_callback_set(
      m_, [](mosquitto*, void* obj, const mosquitto_message* msg, const mosquitto_property*) {
        auto* self = static_cast<TestObserver*>(obj);
        std::lock_guard lock(self->mu_);
        self->received_.push_back(
            {msg->topic,
             std::string(static_cast<const char*>(msg->payload),
                         static_cast<std::size_t>(msg->payloadlen)),
             msg->qos, msg->retain});
        self->cv_.notify_all();
      });
  mosquitto_connect_async(m_, "127.0.0.1", port, 10);
  mosquitto_loop_start(m_);
}

TestObserver::~TestObserver() {
  mosquitto_disconnect(m_);
  mosquitto_loop_stop(m_, false);
  mosquitto_destroy(m_);
}

bool TestObserver::connected(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, timeout, [&] { return connected_; });
}

bool TestObserver::subscribe(const std::string& filter, int qos) {
  if (!connected(std::chrono::seconds(5))) return false;
  int mid = 0;
  if (mosquitto_subscribe_v5(m_, &mid, filter.c_str(), qos, 0, nullptr) != MOSQ_ERR_SUCCESS)
    return false;
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, std::chrono::seconds(5), [&] {
    for (int s : suback_mids_)
      if (s == mid) return true;
    return false;
  });
}

int TestObserver::publish(const std::string& topic, const std::string& payload, int qos,
                          bool retain) {
  if (!connected(std::chrono::seconds(5))) return -1;
  int mid = 0;
  if (mosquitto_publish_v5(m_, &mid, topic.c_str(), static_cast<int>(payload.size()),
                           payload.data(), qos, retain, nullptr) != MOSQ_ERR_SUCCESS)
    return -1;
  std::unique_lock lock(mu_);
  int reason = -1;
  cv_.wait_for(lock, std::chrono::seconds(5), [&] {
    for (auto [m, r] : pub_reasons_)
      if (m == mid) {
        reason = r;
        return true;
      }
    return false;
  });
  return reason;
}

std::optional<TestObserver::Received> TestObserver::wait_for(
    const std::function<bool(const Received&)>& pred, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  std::optional<Received> found;
  cv_.wait_for(lock, timeout, [&] {
    for (const auto& r : received_)
      if (pred(r)) {
        found = r;
        return true;
      }
    return false;
  });
  return found;
}

std::optional<TestObserver::Received> TestObserver::wait_for_topic(
    const std::string& topic, std::chrono::milliseconds timeout) {
  return wait_for([&](const Received& r) { return r.topic == topic; }, timeout);
}

std::vector<TestObserver::Received> TestObserver::received() const {
  std::lock_guard lock(mu_);
  return received_;
}

std::optional<std::string> retained_payload(int port, const std::string& topic,
                                            std::chrono::milliseconds timeout,
                                            const ObserverAuth& auth) {
  static int counter = 0;
  TestObserver o(port, "retained-probe-" + std::to_string(getpid()) + "-" +
                           std::to_string(++counter),
                 auth);
  if (!o.subscribe(topic, 1)) return std::nullopt;
  auto r = o.wait_for([&](const TestObserver::Received& m) { return m.topic == topic && m.retain; },
                      timeout);
  if (!r) return std::nullopt;
  return r->payload;
}

bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!pred()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace catenary::test
