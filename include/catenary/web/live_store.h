// What catenaryd publishes, as the page needs it: the latest payload of every topic below the
// prefix (retained alarm states and predictions arrive at connect, estimates every second),
// the recent events, and a short history of the plotted estimates. Times are passed in.
// Thread-safe: the MQTT thread writes, the HTTP threads read.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace catenary::web {

// One point of a plotted series: event time (epoch s) and value in the series' unit.
struct SeriesPoint {
  double t_s = 0;
  double value = 0;
  std::uint64_t seq = 0;  // the store's sequence when it was added
};

struct StoreCounters {
  std::uint64_t messages = 0;     // handed to on_message
  std::uint64_t ignored = 0;      // outside the prefix, or a topic the page does not use
  std::uint64_t bad_json = 0;     // not a JSON object
};

class LiveStore {
 public:
  // history_s: how much of each series is kept, counted back from its newest point.
  LiveStore(std::string prefix, double history_s, std::size_t max_events = 100);

  // A message as received; received_s is the clock time. An empty payload on a retained
  // topic removes it (a cleared retained message).
  void on_message(std::string_view topic, std::string_view payload, double received_s);

  // Increases with every change; a reader asks for what changed after the value it saw.
  std::uint64_t sequence() const;

  // {suffix: payload} of the topics changed after `after` (0: all); `now` gets the present
  // sequence. Events are not in it (events_after).
  nlohmann::json latest(std::uint64_t after, std::uint64_t* now = nullptr) const;
  std::optional<nlohmann::json> get(const std::string& suffix) const;
  // Every retained alarm state, by "<type>/<subject>".
  std::map<std::string, nlohmann::json> alarms() const;

  // Events (event/alarm, event/command) received after event number `after`, oldest first;
  // each is {"n", "topic", "payload", "received"}.
  nlohmann::json events_after(std::uint64_t after) const;
  std::uint64_t event_count() const;
  // Waits until an event/command reply for `command` on `alarm` arrives with a number above
  // `after`; nullopt after `timeout`.
  std::optional<nlohmann::json> wait_command_reply(const std::string& command, const std::string& alarm,
                                                   std::uint64_t after, std::chrono::milliseconds timeout) const;

  // The plotted series, {name: [[t_s, value], ...]}, and their names: "b/rope-<k>",
  // "f1_hz/catenary-<k>", "deflection_mm/<groove>", "harmonic_mm/<groove>/<n>".
  nlohmann::json history() const;
  // The points added with a sequence in (after, through], in the same shape.
  nlohmann::json history_between(std::uint64_t after, std::uint64_t through) const;
  std::vector<SeriesPoint> series(const std::string& name) const;
  StoreCounters counters() const;

  // The estimate/tension payload that was the latest when estimate/modal/catenary-<k> last
  // arrived: catenaryd publishes both in one evaluation, tension first, so this is the
  // tension that modal estimate was computed from (the latest may be a newer one).
  std::optional<nlohmann::json> tension_paired_with(const std::string& modal_suffix) const;

  // The latest history/trips document catenaryd published (retained, after each trip): the
  // History view's data when the database file cannot be read (docs/web.md, "History"). Kept
  // apart from the topics of /api/state: it is large and changes once a trip.
  std::optional<nlohmann::json> trips_document() const;

 private:
  void record_history(const std::string& suffix, const nlohmann::json& payload, double received_s);
  void append(const std::string& name, double t_s, double value);

  const std::string prefix_;
  const double history_s_;
  const std::size_t max_events_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::uint64_t seq_ = 0;
  struct Entry {
    nlohmann::json payload;
    std::uint64_t seq = 0;
  };
  std::map<std::string, Entry> latest_;
  std::deque<nlohmann::json> events_;
  std::uint64_t event_count_ = 0;
  std::map<std::string, std::deque<SeriesPoint>> series_;
  std::map<std::string, nlohmann::json> paired_tension_;
  std::optional<nlohmann::json> trips_document_;
  StoreCounters counters_;
};

}  // namespace catenary::web
