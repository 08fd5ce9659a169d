#include "catenary/web/trip_history.h"

namespace catenary::web {

std::unique_ptr<TripHistory> make_trip_history(const std::string& path) {
  if (path.empty()) return std::make_unique<NoTripHistory>("no trip history database configured (/web/history_db)");
  // The SQLite reader plugs in here once the trip history database exists.
  return std::make_unique<NoTripHistory>("trip history database " + path + ": not supported by this build yet");
}

}  // namespace catenary::web
