#include "catenary/web/trip_history.h"

#include "catenary/history/store.h"
#include "catenary/history/trips_document.h"

namespace catenary::web {

namespace {

using nlohmann::json;

class StoredTripHistory final : public TripHistory {
 public:
  explicit StoredTripHistory(std::string path) : path_(std::move(path)) {}

  json trips(int limit) const override {
    std::string error;
    auto store = history::Store::open(path_, history::OpenMode::kReadOnly, &error);
    if (!store) return {{"available", false}, {"reason", error}, {"file", path_}, {"trips", json::array()}};
    json doc = history::trips_document(*store, limit);
    doc["file"] = path_;
    doc["source"] = "file";
    return doc;
  }

 private:
  std::string path_;
};

}  // namespace

std::unique_ptr<TripHistory> make_trip_history(const std::string& path) {
  if (path.empty())
    return std::make_unique<NoTripHistory>("no trip history configured (history.enabled or /web/history_db)");
  return std::make_unique<StoredTripHistory>(path);
}

}  // namespace catenary::web
