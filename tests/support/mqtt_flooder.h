// Test support: a publisher that floods a broker at a set message rate, on plain libmosquitto
// (never the code under test), for the flood tests. QoS 1 with a bounded number of PUBLISHes
// awaiting their PUBACK: the broker's pace, not the flooder's queue, limits what is sent, so
// the flooder's own memory stays bounded when the broker falls behind.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

struct mosquitto;

namespace catenary::test {

struct FloodMessage {
  std::string topic;
  std::string payload;
};

struct FloodOptions {
  std::string client_id;
  double rate_hz = 1000;     // messages per second aimed at, > 0
  std::size_t window = 100;  // PUBLISHes awaiting their PUBACK at most
};

class MqttFlooder {
 public:
  // Publishes `messages` in turn, over and over, once started. `messages` must not be empty.
  MqttFlooder(int port, FloodOptions options, std::vector<FloodMessage> messages);
  ~MqttFlooder();  // stop()
  MqttFlooder(const MqttFlooder&) = delete;
  MqttFlooder& operator=(const MqttFlooder&) = delete;

  // Connects (MQTT 5, waiting up to 5 s for the CONNACK) and starts publishing; false with
  // `error` when it could not connect.
  bool start(std::string* error);
  // Stops publishing, waits up to 5 s for the PUBACKs still due, disconnects. Idempotent.
  void stop();

  std::uint64_t sent() const { return sent_; }            // PUBLISHes handed to the library
  std::uint64_t sent_bytes() const { return sent_bytes_; }  // their payload bytes
  std::uint64_t acked() const { return acked_; }          // PUBACK with a reason < 0x80
  std::uint64_t refused() const { return refused_; }      // PUBACK with a reason >= 0x80

 private:
  void publish_loop();

  int port_;
  FloodOptions o_;
  std::vector<FloodMessage> messages_;
  mosquitto* m_ = nullptr;
  // Written by the library's callbacks, which run in the thread that calls mosquitto_loop().
  bool connected_ = false;
  std::size_t outstanding_ = 0;
  bool started_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0}, sent_bytes_{0}, acked_{0}, refused_{0};
  std::thread thread_;
};

}  // namespace catenary::test
