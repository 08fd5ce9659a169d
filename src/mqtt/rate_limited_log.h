// A log that says a repeated failure once, not once per retry (internal to catenary_mqtt).
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <mutex>
#include <string>

namespace catenary::mqtt::detail {

// Logs the first occurrence of a key at the given level, repeats within `interval` at debug,
// and the next one after the interval with the number of repeats, so that a broker that is
// down for a day does not fill the journal. Thread-safe.
class RateLimitedLog {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::seconds kDefaultInterval{30};

  explicit RateLimitedLog(std::chrono::seconds interval = kDefaultInterval) : interval_(interval) {}

  void log(spdlog::logger& logger, spdlog::level::level_enum level, const std::string& key,
           const std::string& text, Clock::time_point now = Clock::now());
  // Forgets every key starting with `prefix`: the next occurrence is logged at once.
  void forget_prefix(const std::string& prefix);

 private:
  struct Entry {
    Clock::time_point last;
    int suppressed;
  };
  std::chrono::seconds interval_;
  std::mutex mu_;
  std::map<std::string, Entry> entries_;
};

}  // namespace catenary::mqtt::detail
