// The page's History view: the trip history database (SQLite, written by catenaryd,
// docs/history.md) read read-only. make_trip_history() gives the reader of /web/history_db
// (by default the daemon's history.path when its history is enabled), or NoTripHistory, which
// says why there is nothing.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

namespace catenary::web {

class TripHistory {
 public:
  virtual ~TripHistory() = default;
  // GET /api/history (docs/web.md, "History"): {"available": bool, "reason" (when not),
  // "file", "trips": [the newest `limit` trips, oldest first, each with its ropes, grooves and
  // the comparison with the baseline], "baseline": [trip ids], "forecast": the estimate/forecast
  // payload after the newest trip or null, "warn_trips"}.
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

// The history of database `path` ("" : none configured). The file is opened read-only at each
// request (a missing file, or one that is not a trip history, answers available: false with
// the reason), so trips written meanwhile appear.
std::unique_ptr<TripHistory> make_trip_history(const std::string& path);

}  // namespace catenary::web
