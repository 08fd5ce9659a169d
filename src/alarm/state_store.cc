#include "catenary/alarm/state_store.h"

#include <cerrno>
#include <cstdio>

#include "catenary/alarm/state_file_json.h"
#include "catenary/json/reader.h"
#include "durable_file.h"

namespace catenary::alarm {

StateStore::StateStore(std::string dir)
    : dir_(std::move(dir)), file_(dir_ + "/" + kStateFileName) {}

bool StateStore::save(const EngineSnapshot& snapshot, std::string* error) const {
  // Indented for people who look at it; replace keeps invalid UTF-8 from throwing.
  const std::string text =
      snapshot_json(snapshot).dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  return durable::replace_file(file_, text, error);
}

StateStore::LoadResult StateStore::load() const {
  LoadResult r;
  std::string text, error;
  switch (durable::read_file(file_, &text, &error)) {
    case durable::ReadStatus::kMissing: r.status = LoadStatus::kMissing; return r;
    case durable::ReadStatus::kFailed:
      r.status = LoadStatus::kUnreadable;
      r.message = error;
      return r;
    case durable::ReadStatus::kOk: break;
  }
  r.status = LoadStatus::kBad;
  if (text.empty()) {
    r.message = file_ + ": empty file (expected the saved alarm state as JSON)";
    return r;
  }
  std::string parse_error;
  const auto doc = json::parse_text(text, &parse_error);
  if (!doc) {
    r.message = file_ + ": not valid JSON: " + parse_error;
    return r;
  }
  json::Problems problems;
  auto snapshot = read_snapshot(*doc, problems);
  if (!snapshot) {
    r.message = problems.text(file_);
    if (!r.message.empty() && r.message.back() == '\n') r.message.pop_back();
    return r;
  }
  r.status = LoadStatus::kLoaded;
  r.snapshot = std::move(*snapshot);
  return r;
}

std::optional<std::string> StateStore::set_aside_unreadable(std::string* error) const {
  const std::string aside = file_ + ".unreadable-" + durable::utc_stamp();
  if (std::rename(file_.c_str(), aside.c_str()) != 0) {
    if (error) *error = durable::system_error("cannot rename", file_, errno);
    return std::nullopt;
  }
  return aside;
}

}  // namespace catenary::alarm
