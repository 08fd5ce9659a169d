// Shared pieces of the MQTT tests: options for a loopback broker, a logger whose lines the
// test can read, and a recorder of the client's callbacks.
#pragma once

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "catenary/mqtt/client.h"
#include "mosquitto_broker.h"

namespace catenary::test {

using namespace std::chrono_literals;

// Bounds for waiting in tests: generous against a loaded machine, small against a hang.
constexpr auto kConnectWait = 5s;
constexpr auto kMessageWait = 5s;

// Options for a client of the test broker: fast reconnects, no jitter, short timeouts.
inline mqtt::Options client_options(int port, const std::string& client_id) {
  mqtt::Options o;
  o.host = "127.0.0.1";
  o.port = port;
  o.client_id = client_id;
  o.keepalive_s = 5;
  o.connect_timeout_s = 2;
  o.session_expiry_s = 300;
  o.backoff = {0.1, 0.5, 0.0, 1};
  o.stop_timeout_ms = 1000;
  return o;
}

// A logger that prints to stderr (warnings and worse) and keeps its last lines readable.
struct CapturingLogger {
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> ring =
      std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(500);
  std::shared_ptr<spdlog::logger> logger;
  explicit CapturingLogger(const std::string& name) {
    auto err = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    err->set_level(spdlog::level::warn);
    logger = std::make_shared<spdlog::logger>(name, spdlog::sinks_init_list{ring, err});
    logger->set_level(spdlog::level::debug);
  }
  bool contains(const std::string& text) const {
    for (const auto& line : ring->last_formatted())
      if (line.find(text) != std::string::npos) return true;
    return false;
  }
  std::size_t count(const std::string& text) const {
    std::size_t n = 0;
    for (const auto& line : ring->last_formatted())
      if (line.find(text) != std::string::npos) ++n;
    return n;
  }
};

// Records what the client reports through its handlers.
struct Recorder {
  std::mutex mu;
  std::vector<bool> connects;  // session_present of each connection
  std::vector<std::tuple<int, bool, int>> deliveries;
  std::vector<mqtt::Dropped> dropped;
  std::atomic<int> disconnects{0};

  mqtt::Handlers handlers() {
    mqtt::Handlers h;
    h.on_connected = [this](bool sp) {
      std::lock_guard lock(mu);
      connects.push_back(sp);
    };
    h.on_disconnected = [this](int) { ++disconnects; };
    h.on_delivered = [this](int mid, bool ok, int reason) {
      std::lock_guard lock(mu);
      deliveries.emplace_back(mid, ok, reason);
    };
    h.on_dropped = [this](const mqtt::Dropped& d) {
      std::lock_guard lock(mu);
      dropped.push_back(d);
    };
    return h;
  }
  std::optional<std::tuple<int, bool, int>> delivery(int mid) {
    std::lock_guard lock(mu);
    for (const auto& d : deliveries)
      if (std::get<0>(d) == mid) return d;
    return std::nullopt;
  }
  std::size_t connect_count() {
    std::lock_guard lock(mu);
    return connects.size();
  }
};

}  // namespace catenary::test
