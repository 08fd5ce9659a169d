#include "catenary/history/alarm_statistics.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace catenary::history {

namespace {
constexpr double kInterval_s = 600;      // EEMUA 191 counts alarms per 10 minutes
constexpr std::size_t kFlood = 10;       // more than 10 in 10 minutes: a flood
constexpr double kChatterWindow_s = 60;  // ISA-18.2 TR5: 3 or more in a minute
constexpr std::size_t kChatterCount = 3;
constexpr std::size_t kTop = 10;
}  // namespace

AlarmStatistics alarm_statistics(const std::vector<AlarmEventRecord>& events, double from, double to) {
  AlarmStatistics s;
  s.from_t_s = from;
  s.to_t_s = to;
  const double duration = std::max(0.0, to - from);
  s.intervals = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(duration / kInterval_s)));
  std::vector<std::size_t> per_interval(s.intervals, 0);
  std::map<std::string, std::vector<double>> raised_at;
  struct Last {
    bool active = false;
    double since = 0;
    std::string severity;
  };
  std::map<std::string, Last> last;
  for (const AlarmEventRecord& e : events) {
    if (e.t_s > to) break;
    const std::string name = e.type + "/" + e.subject;
    Last& l = last[name];
    const bool active = e.to == "unack_active" || e.to == "ack_active";
    if (active && !l.active) l.since = e.t_s;
    l.active = active;
    l.severity = e.severity;
    if (e.t_s < from || !e.raised()) continue;
    ++s.raised;
    raised_at[name].push_back(e.t_s);
    const auto i = std::min(s.intervals - 1, static_cast<std::size_t>((e.t_s - from) / kInterval_s));
    ++per_interval[i];
  }
  s.per_10_min = duration > 0 ? static_cast<double>(s.raised) / (duration / kInterval_s) : 0;
  std::size_t floods = 0;
  for (std::size_t n : per_interval) {
    s.peak_per_10_min = std::max(s.peak_per_10_min, n);
    if (n > kFlood) ++floods;
  }
  s.flood_pct = 100.0 * static_cast<double>(floods) / static_cast<double>(s.intervals);
  for (const auto& [name, l] : last)
    if (l.active) s.standing.push_back({name, l.severity, l.since, to - l.since});
  std::sort(s.standing.begin(), s.standing.end(), [](const StandingAlarm& a, const StandingAlarm& b) {
    return a.active_s != b.active_s ? a.active_s > b.active_s : a.alarm < b.alarm;
  });
  for (const auto& [name, ts] : raised_at) {
    const double share = s.raised ? 100.0 * static_cast<double>(ts.size()) / static_cast<double>(s.raised) : 0;
    s.most_frequent.push_back({name, ts.size(), share});
    for (std::size_t i = 0; i + kChatterCount - 1 < ts.size(); ++i) {
      if (ts[i + kChatterCount - 1] - ts[i] <= kChatterWindow_s) {
        s.chattering.push_back({name, ts.size(), share});
        break;
      }
    }
  }
  auto by_count = [](const AlarmCount& a, const AlarmCount& b) {
    return a.raised != b.raised ? a.raised > b.raised : a.alarm < b.alarm;
  };
  std::sort(s.most_frequent.begin(), s.most_frequent.end(), by_count);
  if (s.most_frequent.size() > kTop) s.most_frequent.resize(kTop);
  std::sort(s.chattering.begin(), s.chattering.end(), by_count);
  return s;
}

}  // namespace catenary::history
