// The hook for the trip history database (SQLite, written elsewhere): the page's History view
// asks it for the recorded trips. Until a backend exists the service holds NoTripHistory,
// which says why there is nothing; a backend implements TripHistory and is chosen in
// make_trip_history() from /web/history_db (docs/web.md, "History").
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

namespace catenary::web {

class TripHistory {
 public:
  virtual ~TripHistory() = default;
  // {"available": bool, "reason": string (when not), "trips": [...]}: the newest trips first,
  // at most `limit`.
  virtual nlohmann::json trips(int limit) const = 0;
};

class NoTripHistory final : public TripHistory {
 public:
  explicit NoTripHistory(std::string reason) : reason_(std::move(reason)) {}
  nlohmann::json trips(int) const override {
    return {{"available", false}, {"reason", reason_}, {"trips", nlohmann::json::array()}};
  }

 private:
  std::string reason_;
};

// The history of database `path` ("" : none configured).
std::unique_ptr<TripHistory> make_trip_history(const std::string& path);

}  // namespace catenary::web
