#include "rate_limited_log.h"

namespace catenary::mqtt::detail {

void RateLimitedLog::log(spdlog::logger& logger, spdlog::level::level_enum level,
                         const std::string& key, const std::string& text, Clock::time_point now) {
  int repeats = 0;
  {
    std::lock_guard lock(mu_);
    // A bound on the keys: failure texts can carry changing details.
    if (entries_.size() > 256) entries_.clear();
    auto [it, fresh] = entries_.try_emplace(key, Entry{now, 0});
    if (!fresh) {
      if (now - it->second.last < interval_) {
        ++it->second.suppressed;
        level = spdlog::level::debug;
      } else {
        repeats = it->second.suppressed;
        it->second = Entry{now, 0};
      }
    }
  }
  if (repeats > 0)
    logger.log(level, "{} ({} similar messages in the last {} s)", text, repeats, interval_.count());
  else
    logger.log(level, "{}", text);
}

void RateLimitedLog::forget_prefix(const std::string& prefix) {
  std::lock_guard lock(mu_);
  for (auto it = entries_.lower_bound(prefix);
       it != entries_.end() && it->first.compare(0, prefix.size(), prefix) == 0;)
    it = entries_.erase(it);
}

}  // namespace catenary::mqtt::detail
