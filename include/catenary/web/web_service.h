// catenary-web, the engineer's page: an HTTP server (cpp-httplib) on a loopback address by
// default, fed by an MQTT session that subscribes to what catenaryd publishes. It serves the
// page, a JSON API under /api/ and an event stream; authenticated operators acknowledge and
// shelve alarms through catenaryd's own commands. docs/web.md.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "catenary/web/web_config.h"

namespace spdlog {
class logger;
}

namespace catenary::web {

class WebService {
 public:
  // Reads the users (file, or the systemd credential `web-users`) and the static files; null
  // with `error` naming what could not be used.
  static std::unique_ptr<WebService> create(WebServiceConfig config, std::shared_ptr<spdlog::logger> logger,
                                            std::string* error);
  ~WebService();  // stop()
  WebService(const WebService&) = delete;
  WebService& operator=(const WebService&) = delete;

  // Binds the listener (false with `error` when the address cannot be bound), then starts
  // the HTTP thread and the MQTT client (which connects in the background).
  bool start(std::string* error);
  // Ends the event streams, stops the HTTP server and the client. Idempotent.
  void stop();

  int port() const;                 // the bound port
  bool http_running() const;
  std::uint64_t mqtt_progress() const;
  std::string status_line() const;  // for systemd's STATUS=
  // Reads the users again (SIGHUP); a bad file keeps the old users.
  bool reload_users(std::string* error);

  struct Impl;

 private:
  explicit WebService(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace catenary::web
