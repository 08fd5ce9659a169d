// The trip history on disk: one SQLite database file (docs/history.md). WAL journal with
// synchronous=FULL: one transaction per trip, so a crash (of the process or of the machine)
// loses at most the trip under way and leaves a database that passes integrity_check. The
// schema is versioned (PRAGMA user_version) and older files are migrated when opened for
// writing, or read through an in-memory migrated copy when opened read-only.
//
// Nothing here throws: failures come back as nullopt/false with a message naming the file.
// Not thread-safe: one thread uses a Store.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "catenary/history/trip_record.h"

namespace catenary::history {

// The schema this code writes; it reads every version from 1 up to this one.
inline constexpr int kSchemaVersion = 3;

enum class OpenMode { kReadWrite, kReadOnly };

// Oldest trips are dropped first (baseline trips are kept: the fingerprint needs them).
struct RetentionOptions {
  std::optional<double> max_age_days;  // trips that ended this long before the newest one
  std::optional<double> max_size_mib;  // the database's used pages (the newest trip always stays)
  // Empty when consistent; else what is wrong, naming the key.
  std::string check() const;
};

struct RetentionResult {
  std::size_t trips_dropped = 0;
  std::size_t alarm_events_dropped = 0;
};

struct BaselineMark {
  std::int64_t trip_id = 0;
  double marked_t_s = 0;
  std::string by;       // who marked it ("commissioning" for the first trips)
  std::string source;   // "commissioning" | "command"
};

class Store {
 public:
  // Opens (kReadWrite: creates when missing, migrates when older) a history file. nullptr and
  // `error` (naming the file) for a file that is no SQLite database, a database that is no
  // history, a newer schema, a read-only file opened for writing, a missing file opened
  // read-only, or any other SQLite failure.
  static std::unique_ptr<Store> open(const std::string& file, OpenMode mode, std::string* error);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& file() const { return file_; }
  // The schema version of the file as it was found (before any migration).
  int found_schema_version() const { return found_version_; }
  // The last error of a failed call, naming the file.
  const std::string& error() const { return error_; }

  // Writes one trip (ropes, wheels, harmonics, its alarms and those before it) in one
  // transaction; returns its id (increasing).
  std::optional<std::int64_t> add_trip(const TripRecord& trip);
  // Alarm transitions outside any trip (written at once, ids deduplicated).
  bool add_alarm_events(const std::vector<AlarmEventRecord>& events);

  // Trips whose end lies in [from_t_s, to_t_s] (unbounded when nullopt), ascending, complete.
  std::vector<TripRecord> trips(std::optional<double> from_t_s = std::nullopt,
                                std::optional<double> to_t_s = std::nullopt);
  // The newest `count` trips, ascending.
  std::vector<TripRecord> recent_trips(std::size_t count);
  std::optional<TripRecord> trip(std::int64_t id);
  std::int64_t trip_count();
  // Transitions with t in [from, to], ascending by t (then id).
  std::vector<AlarmEventRecord> alarm_events(std::optional<double> from_t_s = std::nullopt,
                                             std::optional<double> to_t_s = std::nullopt);

  // Baseline marks, ascending trip id.
  std::vector<BaselineMark> baseline();
  // Replaces the baseline by the stored trips with from <= id <= to; the marked ids (empty
  // and `error()` when no stored trip is in the range or the write failed).
  std::vector<std::int64_t> set_baseline(std::int64_t from_id, std::int64_t to_id, const std::string& by,
                                         const std::string& source, double t_s);
  // Adds one trip to the baseline.
  bool add_baseline(std::int64_t trip_id, const std::string& by, const std::string& source, double t_s);

  // Settings: the hoist facts the forecast and the report need, and the history's own state.
  bool set_setting(const std::string& key, double value);
  bool set_setting(const std::string& key, const std::string& value);
  std::optional<double> setting_number(const std::string& key);
  std::optional<std::string> setting_text(const std::string& key);

  // Drops the oldest trips (and the alarm transitions before the oldest trip kept) by age
  // relative to now_s (epoch s, the newest trip's end in practice) and by size.
  std::optional<RetentionResult> apply_retention(const RetentionOptions& options, double now_s);
  // Bytes of the database's used pages ((page_count - freelist_count) * page_size).
  std::int64_t used_bytes();
  // "ok" or SQLite's list of problems.
  std::string integrity_check();

 private:
  Store() = default;
  bool fail(const std::string& what);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string file_;
  int found_version_ = 0;
  std::string error_;
};

}  // namespace catenary::history
