// catenary-web: the engineer's page over what catenaryd publishes (docs/web.md). A thin main
// over catenary::web; exit codes 0 ok, 1 runtime failure, 2 usage or configuration error.
#include <signal.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "catenary/web/auth.h"
#include "catenary/web/web_config.h"
#include "catenary/web/web_service.h"

namespace {

constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2;

std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};

void on_signal(int sig) {
  if (sig == SIGHUP) g_reload = true;
  else g_stop = true;
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaction(s, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& level) {
  auto logger = std::make_shared<spdlog::logger>("catenary-web", std::make_shared<spdlog::sinks::stderr_sink_mt>());
  // Under systemd the journal adds the time.
  const bool systemd = std::getenv("JOURNAL_STREAM") || std::getenv("INVOCATION_ID");
  logger->set_pattern(systemd ? "%l: %v" : "[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);
  return logger;
}

int check_config(const std::string& file) {
  std::string error;
  const auto c = catenary::web::load_web_service_config(file, &error);
  if (!c) {
    std::cerr << error << (error.empty() || error.back() != '\n' ? "\n" : "");
    return kExitUsage;
  }
  if (!c->web.users_file.empty()) {
    if (auto users = catenary::web::UserTable::load(c->web.users_file, &error); !users) {
      std::cerr << error << "\n";
      return kExitUsage;
    }
  }
  std::cout << file << ": ok: hoist " << c->daemon.monitor.hoist.site << "/" << c->daemon.monitor.hoist.hoist << ", prefix "
            << c->daemon.monitor.topic_prefix << ", broker " << c->daemon.broker.host << ":" << c->daemon.broker.port
            << ", page on http://" << c->web.listen_address << ":" << c->web.port << "/, "
            << (c->web.users_file.empty() ? "users from the credential web-users or none (read-only)"
                                          : "users from " + c->web.users_file)
            << "\n";
  return kExitOk;
}

// A hash for the users file from the password on standard input (one line).
int hash_password(const std::string& user) {
  if (!catenary::web::valid_user_name(user)) {
    std::cerr << "catenary-web: user name \"" << user << "\": expected 1..64 of A-Z a-z 0-9 . _ @ -\n";
    return kExitUsage;
  }
  if (isatty(STDIN_FILENO)) std::cerr << "password for " << user << ": " << std::flush;
  std::string password;
  std::getline(std::cin, password);
  if (password.empty()) {
    std::cerr << "catenary-web: empty password\n";
    return kExitUsage;
  }
  std::string error;
  const auto hash = catenary::web::hash_password(password, &error);
  if (!hash) {
    std::cerr << "catenary-web: " << error << "\n";
    return kExitFailure;
  }
  std::cout << user << ":" << *hash << "\n";
  return kExitOk;
}

int run(const std::string& file) {
  install_signal_handlers();
  std::string error;
  auto config = catenary::web::load_web_service_config(file, &error);
  if (!config) {
    std::cerr << error << (error.empty() || error.back() != '\n' ? "\n" : "");
    return kExitUsage;
  }
  auto log = make_logger(config->daemon.log_level);
  auto service = catenary::web::WebService::create(std::move(*config), log, &error);
  if (!service) {
    log->error("{}", error);
    return kExitFailure;
  }
  if (!service->start(&error)) {
    log->error("{}", error);
    return kExitFailure;
  }
  sd_notify(0, "READY=1");
  std::uint64_t usec = 0;
  const bool watchdog = sd_watchdog_enabled(0, &usec) > 0;
  auto last_ping = std::chrono::steady_clock::now();
  auto last_status = last_ping - std::chrono::hours(1);
  std::uint64_t last_progress = service->mqtt_progress();
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (g_reload.exchange(false)) {
      if (!service->reload_users(&error)) log->error("reload refused, the users stay as they were: {}", error);
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_status > std::chrono::seconds(5)) {
      sd_notifyf(0, "STATUS=%s", service->status_line().c_str());
      last_status = now;
    }
    // The watchdog is fed only while the HTTP server runs and the MQTT thread moves.
    if (watchdog && now - last_ping > std::chrono::microseconds(usec / 2)) {
      const std::uint64_t progress = service->mqtt_progress();
      if (service->http_running() && progress != last_progress) {
        sd_notify(0, "WATCHDOG=1");
        last_ping = now;
      } else {
        log->warn("{} is stuck: no watchdog ping", service->http_running() ? "the MQTT thread" : "the HTTP server");
      }
      last_progress = progress;
    }
  }
  sd_notify(0, "STOPPING=1");
  log->info("stopping");
  service->stop();
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenary-web " CATENARY_VERSION ": the engineer's page over what catenaryd publishes"};
  app.set_version_flag("--version", std::string("catenary-web ") + CATENARY_VERSION);
  std::string config_file = "/etc/catenaryd/catenaryd.json";
  std::string check_file, hash_user;
  app.add_option("--config", config_file, "catenaryd's configuration file, with its `web` section")
      ->capture_default_str();
  auto* check = app.add_option("--check-config", check_file,
                               "validate the file (catenaryd's part and `web`): every problem with its key path");
  auto* hash = app.add_option("--hash-password", hash_user,
                              "print a users-file line \"USER:hash\" for the password read from stdin");
  check->excludes(hash);
  CLI11_PARSE(app, argc, argv);
  if (*check) return check_config(check_file);
  if (*hash) return hash_password(hash_user);
  return run(config_file);
}
