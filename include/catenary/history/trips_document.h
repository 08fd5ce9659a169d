// The trip history as a document (docs/history.md, "The trips document"): the newest trips
// with their ropes, grooves and the comparison with the baseline, the baseline, the forecast
// after the newest trip. The page's History view shows it (GET /api/history); catenaryd
// publishes it retained on history/trips after each trip, so that a reader that cannot open
// the database file (another user under systemd) has it from the broker.
#pragma once

#include <nlohmann/json.hpp>

#include "catenary/history/store.h"

namespace catenary::history {

// The trips kept for the document: 50, the History view's plots.
inline constexpr int kDocumentTrips = 50;

// {"available": true, "trips": [the newest `limit` trips, oldest first], "baseline": [trip
// ids], "forecast": the estimate/forecast payload after the newest trip or null, "warn_trips"}.
nlohmann::json trips_document(Store& store, int limit = kDocumentTrips);

}  // namespace catenary::history
