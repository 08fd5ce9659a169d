#include "mosquitto_broker.h"

#include <arpa/inet.h>
#include <fcntl.h>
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

}  // namespace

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
  // Private keys for the owner only, as catenaryd requires of its key file.
  for (const std::string& key : {pki.ca_key, pki.server_key, pki.client_key})
    std::filesystem::permissions(key, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  return pki;
}

bool MosquittoBroker::available() { return access(binary().c_str(), X_OK) == 0; }

std::string MosquittoBroker::dynamic_security_plugin() {
  const char* env = std::getenv("CATENARY_MOSQUITTO_DYNSEC");
  return env && *env ? env : "/usr/lib/x86_64-linux-gnu/mosquitto_dynamic_security.so";
}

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
  if (!options_.dynamic_security.empty()) {
    // Written once: the plugin saves its state into the file.
    if (!config_written_ && !write_text(dir_.file("dynsec.json"), options_.dynamic_security))
      return fail("cannot write the dynamic security file");
    c << "plugin " << dynamic_security_plugin() << "\n";
    c << "plugin_opt_config_file " << dir_.file("dynsec.json") << "\n";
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

}  // namespace catenary::test
