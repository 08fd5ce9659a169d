#include "catenary/history/store.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "schema.h"
#include "sqlite.h"

namespace catenary::history {

using sql::Database;
using sql::Statement;

struct Store::Impl {
  Database db;
  bool read_only = false;
};

namespace {

constexpr int kBusyTimeoutMs = 5000;

// Applies migrations from `from` to kSchemaVersion in one transaction.
bool migrate(Database& db, int from, std::string* why) {
  if (!db.exec("BEGIN IMMEDIATE")) {
    *why = db.error();
    return false;
  }
  const auto& steps = schema::migrations();
  for (int v = from; v < kSchemaVersion; ++v) {
    if (!db.exec(steps[static_cast<size_t>(v)])) {
      *why = "migration to schema version " + std::to_string(v + 1) + " failed: " + db.error();
      db.exec("ROLLBACK");
      return false;
    }
  }
  if (!db.exec("PRAGMA application_id = " + std::to_string(schema::kApplicationId)) ||
      !db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion)) || !db.exec("COMMIT")) {
    *why = db.error();
    db.exec("ROLLBACK");
    return false;
  }
  return true;
}

AlarmEventRecord read_alarm(Statement& s) {
  AlarmEventRecord a;
  a.event_id = static_cast<std::uint64_t>(s.integer(0).value_or(0));
  a.t_s = s.real(1).value_or(0);
  a.type = s.text_or(2, "");
  a.subject = s.text_or(3, "");
  a.from = s.text_or(4, "");
  a.to = s.text_or(5, "");
  a.cause = s.text_or(6, "");
  a.severity = s.text_or(7, "");
  a.value = s.real(8);
  a.limit = s.real(9);
  a.unit = s.text_or(10, "");
  a.message = s.text_or(11, "");
  a.installation_id = s.text_or(12, "");
  a.run = s.integer(13).value_or(0);
  return a;
}

constexpr const char* kAlarmColumns =
    "event_id, t, type, subject, from_state, to_state, cause, severity, value, limit_value, unit, message, "
    "installation_id, run";

bool insert_alarm(Statement& s, const AlarmEventRecord& a, std::optional<std::int64_t> trip_id) {
  s.bind_int(1, static_cast<std::int64_t>(a.event_id)).bind_int(2, trip_id).bind(3, std::optional<double>(a.t_s));
  s.bind(4, a.type).bind(5, a.subject).bind(6, a.from).bind(7, a.to).bind(8, a.cause).bind(9, a.severity);
  s.bind(10, a.value).bind(11, a.limit).bind(12, a.unit).bind(13, a.message);
  s.bind(14, a.installation_id).bind_int(15, a.run);
  return s.run();
}

constexpr const char* kInsertAlarm =
    "INSERT OR IGNORE INTO alarm_events (event_id, trip_id, t, type, subject, from_state, to_state, cause, "
    "severity, value, limit_value, unit, message, installation_id, run) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)";

}  // namespace

std::string RetentionOptions::check() const {
  if (max_age_days && !(std::isfinite(*max_age_days) && *max_age_days > 0))
    return "retention max_age_days: expected a number of days > 0";
  if (max_size_mib && !(std::isfinite(*max_size_mib) && *max_size_mib > 0))
    return "retention max_size_mib: expected a size in MiB > 0";
  return {};
}

Store::~Store() = default;

bool Store::fail(const std::string& what) {
  error_ = file_ + ": " + what + ": " + impl_->db.error();
  return false;
}

std::unique_ptr<Store> Store::open(const std::string& file, OpenMode mode, std::string* error) {
  auto refuse = [&](const std::string& why) -> std::unique_ptr<Store> {
    if (error) *error = file + ": " + why;
    return nullptr;
  };
  std::error_code ec;
  const bool exists = std::filesystem::exists(file, ec);
  if (exists && std::filesystem::is_directory(file, ec)) return refuse("is a directory, not a history file");
  if (mode == OpenMode::kReadOnly && !exists) return refuse("no such file");
  if (mode == OpenMode::kReadWrite && exists && ::access(file.c_str(), W_OK) != 0)
    return refuse("the file is read-only: the history cannot be written there (check its permissions)");

  std::unique_ptr<Store> store(new Store());
  store->file_ = file;
  store->impl_ = std::make_unique<Impl>();
  store->impl_->read_only = mode == OpenMode::kReadOnly;
  Database& db = store->impl_->db;
  const int flags = mode == OpenMode::kReadOnly ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (!db.open(file, flags)) return refuse("cannot open: " + db.error());
  sqlite3_busy_timeout(db.handle(), kBusyTimeoutMs);

  // A file that is not a database fails at its first read (SQLITE_NOTADB).
  const auto app_id = db.query_int("PRAGMA application_id");
  if (!app_id) {
    if ((db.error_code() & 0xff) == SQLITE_NOTADB) return refuse("not an SQLite database (" + db.error() + ")");
    return refuse("cannot read: " + db.error());
  }
  const auto version = db.query_int("PRAGMA user_version");
  const auto tables = db.query_int("SELECT count(*) FROM sqlite_master");
  if (!version || !tables) return refuse("cannot read: " + db.error());
  const bool empty = *app_id == 0 && *version == 0 && *tables == 0;
  if (!empty && *app_id != schema::kApplicationId)
    return refuse("an SQLite database, but not a catenaryd trip history (application_id " + std::to_string(*app_id) + ")");
  if (*version > kSchemaVersion)
    return refuse("history schema version " + std::to_string(*version) + " is newer than this program reads (1.." +
                  std::to_string(kSchemaVersion) + "): use a newer catenaryd");
  if (!empty && *version < 1) return refuse("a trip history without a schema version (damaged?)");
  store->found_version_ = static_cast<int>(*version);

  if (mode == OpenMode::kReadOnly) {
    if (empty) return refuse("an empty database, not a trip history");
    if (*version < kSchemaVersion) {
      // Read an older file through a migrated copy in memory: the file itself is not touched.
      Database mem;
      if (!mem.open(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)) return refuse(mem.error());
      sqlite3_backup* b = sqlite3_backup_init(mem.handle(), "main", db.handle(), "main");
      if (!b) return refuse("cannot copy for reading: " + std::string(sqlite3_errmsg(mem.handle())));
      sqlite3_backup_step(b, -1);
      if (sqlite3_backup_finish(b) != SQLITE_OK) return refuse("cannot copy for reading: " + std::string(sqlite3_errmsg(mem.handle())));
      std::string why;
      if (!migrate(mem, static_cast<int>(*version), &why)) return refuse(why);
      db = std::move(mem);
    }
    db.exec("PRAGMA foreign_keys = ON");
    return store;
  }

  if (sqlite3_db_readonly(db.handle(), "main") == 1)
    return refuse("the file is read-only: the history cannot be written there (check its permissions)");
  // auto_vacuum only takes effect before the first table: set it on a new file, so that
  // retention can give pages back (PRAGMA incremental_vacuum).
  if (empty && !db.exec("PRAGMA auto_vacuum = INCREMENTAL")) return refuse("cannot initialise: " + db.error());
  const auto journal = db.query_text("PRAGMA journal_mode = WAL");
  if (!journal || *journal != "wal")
    return refuse("cannot use the WAL journal (" + (journal ? "journal mode " + *journal : db.error()) +
                  "); is the directory writable?");
  if (!db.exec("PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON")) return refuse(db.error());
  if (*version < kSchemaVersion) {
    std::string why;
    if (!migrate(db, static_cast<int>(*version), &why)) return refuse(why);
  }
  return store;
}

std::optional<std::int64_t> Store::add_trip(const TripRecord& r) {
  if (impl_->read_only) {
    error_ = file_ + ": opened read-only";
    return std::nullopt;
  }
  Database& db = impl_->db;
  if (!db.exec("BEGIN IMMEDIATE")) return fail("cannot start the trip's transaction"), std::nullopt;
  auto rollback = [&](const char* what) -> std::optional<std::int64_t> {
    fail(what);
    db.exec("ROLLBACK");
    return std::nullopt;
  };
  const TripEvent& t = r.trip;
  {
    Statement s(db,
                "INSERT INTO trips (start_t, end_t, cruise_start_t, cruise_end_t, direction, load, "
                "cruise_speed_m_per_s, accel_m_per_s2, decel_m_per_s2, distance_m, mean_tension_n, source, degraded, "
                "clear_spacing_mm) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
    s.bind(1, std::optional<double>(t.start_t_s)).bind(2, std::optional<double>(t.end_t_s));
    s.bind(3, t.cruise_start_t_s).bind(4, t.cruise_end_t_s).bind(5, t.direction).bind(6, t.load);
    s.bind(7, t.cruise_speed_m_per_s).bind(8, t.accel_m_per_s2).bind(9, t.decel_m_per_s2).bind(10, t.distance_m);
    s.bind(11, r.mean_tension_n).bind(12, t.source.empty() ? std::nullopt : std::optional<std::string>(t.source));
    s.bind(13, t.degraded).bind(14, r.clear_spacing_mm);
    if (!s.run()) return rollback("cannot write the trip");
  }
  const std::int64_t id = sqlite3_last_insert_rowid(db.handle());
  {
    Statement s(db,
                "INSERT INTO trip_ropes (trip_id, rope, b_mean, b_min, b_max, tension_mean_n, f1_hz, f2_hz, "
                "resonance_margin_pct, predicted_max_mm, measured_max_mm) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
    for (const RopeRecord& p : r.ropes) {
      s.bind_int(1, id).bind_int(2, p.rope).bind(3, p.b_mean).bind(4, p.b_min).bind(5, p.b_max);
      s.bind(6, p.tension_mean_n).bind(7, p.f1_hz).bind(8, p.f2_hz).bind(9, p.resonance_margin_pct);
      s.bind(10, p.predicted_max_mm).bind(11, p.measured_max_mm);
      if (!s.run()) return rollback("cannot write the trip's ropes");
    }
  }
  {
    Statement s(db, "INSERT INTO trip_wheels (trip_id, wheel, deflection_mm, limit_mm) VALUES (?1, ?2, ?3, ?4)");
    for (const WheelRecord& w : r.wheels) {
      s.bind_int(1, id).bind(2, w.wheel).bind(3, w.deflection_mm).bind(4, w.limit_mm);
      if (!s.run()) return rollback("cannot write the trip's grooves");
    }
  }
  {
    Statement s(db,
                "INSERT INTO trip_harmonics (trip_id, wheel, harmonic, amplitude_mm, phase_deg) VALUES (?1, ?2, ?3, ?4, ?5)");
    for (const HarmonicRecord& h : r.harmonics) {
      s.bind_int(1, id).bind(2, h.wheel).bind_int(3, h.order).bind(4, std::optional<double>(h.amplitude_mm)).bind(5, h.phase_deg);
      if (!s.run()) return rollback("cannot write the trip's harmonics");
    }
  }
  {
    Statement s(db, kInsertAlarm);
    for (const AlarmEventRecord& a : r.alarms)
      if (!insert_alarm(s, a, id)) return rollback("cannot write the trip's alarms");
    for (const AlarmEventRecord& a : r.alarms_before)
      if (!insert_alarm(s, a, std::nullopt)) return rollback("cannot write the alarms before the trip");
  }
  if (!db.exec("COMMIT")) return rollback("cannot commit the trip");
  return id;
}

bool Store::add_alarm_events(const std::vector<AlarmEventRecord>& events) {
  Database& db = impl_->db;
  if (!db.exec("BEGIN IMMEDIATE")) return fail("cannot start a transaction");
  Statement s(db, kInsertAlarm);
  for (const AlarmEventRecord& a : events) {
    if (!insert_alarm(s, a, std::nullopt)) {
      fail("cannot write alarm transitions");
      db.exec("ROLLBACK");
      return false;
    }
  }
  if (!db.exec("COMMIT")) return fail("cannot commit alarm transitions");
  return true;
}

namespace {

constexpr const char* kTripColumns =
    "id, start_t, end_t, cruise_start_t, cruise_end_t, direction, load, cruise_speed_m_per_s, accel_m_per_s2, "
    "decel_m_per_s2, distance_m, mean_tension_n, source, degraded, clear_spacing_mm";

TripRecord read_trip_row(Statement& s) {
  TripRecord r;
  r.id = s.integer(0).value_or(0);
  TripEvent& t = r.trip;
  t.start_t_s = s.real(1).value_or(0);
  t.end_t_s = s.real(2).value_or(0);
  t.cruise_start_t_s = s.real(3);
  t.cruise_end_t_s = s.real(4);
  t.direction = s.text(5);
  t.load = s.text(6);
  t.cruise_speed_m_per_s = s.real(7);
  t.accel_m_per_s2 = s.real(8);
  t.decel_m_per_s2 = s.real(9);
  t.distance_m = s.real(10);
  r.mean_tension_n = s.real(11);
  t.source = s.text_or(12, "");
  t.degraded = s.text(13);
  r.clear_spacing_mm = s.real(14);
  return r;
}

void fill_trip(Database& db, TripRecord& r) {
  {
    Statement s(db,
                "SELECT rope, b_mean, b_min, b_max, tension_mean_n, f1_hz, f2_hz, resonance_margin_pct, "
                "predicted_max_mm, measured_max_mm FROM trip_ropes WHERE trip_id = ?1 ORDER BY rope");
    s.bind_int(1, r.id);
    while (s.step()) {
      RopeRecord p;
      p.rope = static_cast<int>(s.integer(0).value_or(0));
      p.b_mean = s.real(1);
      p.b_min = s.real(2);
      p.b_max = s.real(3);
      p.tension_mean_n = s.real(4);
      p.f1_hz = s.real(5);
      p.f2_hz = s.real(6);
      p.resonance_margin_pct = s.real(7);
      p.predicted_max_mm = s.real(8);
      p.measured_max_mm = s.real(9);
      r.ropes.push_back(p);
    }
  }
  {
    // Sheaves by number, then the drum.
    Statement s(db,
                "SELECT wheel, deflection_mm, limit_mm FROM trip_wheels WHERE trip_id = ?1 "
                "ORDER BY wheel = 'drum', length(wheel), wheel");
    s.bind_int(1, r.id);
    while (s.step()) r.wheels.push_back({s.text_or(0, ""), s.real(1), s.real(2)});
  }
  {
    Statement s(db,
                "SELECT wheel, harmonic, amplitude_mm, phase_deg FROM trip_harmonics WHERE trip_id = ?1 "
                "ORDER BY wheel = 'drum', length(wheel), wheel, harmonic");
    s.bind_int(1, r.id);
    while (s.step())
      r.harmonics.push_back({s.text_or(0, ""), static_cast<int>(s.integer(1).value_or(0)), s.real(2).value_or(0), s.real(3)});
  }
  {
    Statement s(db, std::string("SELECT ") + kAlarmColumns + " FROM alarm_events WHERE trip_id = ?1 ORDER BY t, event_id");
    s.bind_int(1, r.id);
    while (s.step()) r.alarms.push_back(read_alarm(s));
  }
}

}  // namespace

std::vector<TripRecord> Store::trips(std::optional<double> from_t_s, std::optional<double> to_t_s) {
  Database& db = impl_->db;
  std::vector<TripRecord> out;
  Statement s(db, std::string("SELECT ") + kTripColumns +
                      " FROM trips WHERE (?1 IS NULL OR end_t >= ?1) AND (?2 IS NULL OR end_t <= ?2) ORDER BY id");
  s.bind(1, from_t_s).bind(2, to_t_s);
  while (s.step()) out.push_back(read_trip_row(s));
  for (TripRecord& r : out) fill_trip(db, r);
  return out;
}

std::vector<TripRecord> Store::recent_trips(std::size_t count) {
  Database& db = impl_->db;
  std::vector<TripRecord> out;
  Statement s(db, std::string("SELECT ") + kTripColumns + " FROM trips ORDER BY id DESC LIMIT ?1");
  s.bind_int(1, static_cast<std::int64_t>(count));
  while (s.step()) out.push_back(read_trip_row(s));
  std::reverse(out.begin(), out.end());
  for (TripRecord& r : out) fill_trip(db, r);
  return out;
}

std::optional<TripRecord> Store::trip(std::int64_t id) {
  Database& db = impl_->db;
  Statement s(db, std::string("SELECT ") + kTripColumns + " FROM trips WHERE id = ?1");
  s.bind_int(1, id);
  if (!s.step()) return std::nullopt;
  TripRecord r = read_trip_row(s);
  fill_trip(db, r);
  return r;
}

std::int64_t Store::trip_count() { return impl_->db.query_int("SELECT count(*) FROM trips").value_or(0); }

std::vector<AlarmEventRecord> Store::alarm_events(std::optional<double> from_t_s, std::optional<double> to_t_s) {
  std::vector<AlarmEventRecord> out;
  Statement s(impl_->db, std::string("SELECT ") + kAlarmColumns +
                             " FROM alarm_events WHERE (?1 IS NULL OR t >= ?1) AND (?2 IS NULL OR t <= ?2) ORDER BY t, event_id");
  s.bind(1, from_t_s).bind(2, to_t_s);
  while (s.step()) out.push_back(read_alarm(s));
  return out;
}

std::vector<BaselineMark> Store::baseline() {
  std::vector<BaselineMark> out;
  Statement s(impl_->db, "SELECT trip_id, marked_t, marked_by, source FROM baseline ORDER BY trip_id");
  while (s.step()) out.push_back({s.integer(0).value_or(0), s.real(1).value_or(0), s.text_or(2, ""), s.text_or(3, "")});
  return out;
}

std::vector<std::int64_t> Store::set_baseline(std::int64_t from_id, std::int64_t to_id, const std::string& by,
                                              const std::string& source, double t_s) {
  Database& db = impl_->db;
  std::vector<std::int64_t> ids;
  {
    Statement s(db, "SELECT id FROM trips WHERE id BETWEEN ?1 AND ?2 ORDER BY id");
    s.bind_int(1, from_id).bind_int(2, to_id);
    while (s.step()) ids.push_back(s.integer(0).value_or(0));
  }
  if (ids.empty()) {
    error_ = file_ + ": no stored trip with an id in " + std::to_string(from_id) + ".." + std::to_string(to_id);
    return {};
  }
  if (!db.exec("BEGIN IMMEDIATE") || !db.exec("DELETE FROM baseline")) {
    fail("cannot replace the baseline");
    db.exec("ROLLBACK");
    return {};
  }
  Statement s(db, "INSERT INTO baseline (trip_id, marked_t, marked_by, source) VALUES (?1, ?2, ?3, ?4)");
  for (std::int64_t id : ids) {
    s.bind_int(1, id).bind(2, std::optional<double>(t_s)).bind(3, by).bind(4, source);
    if (!s.run()) {
      fail("cannot mark the baseline");
      db.exec("ROLLBACK");
      return {};
    }
  }
  if (!db.exec("COMMIT")) {
    fail("cannot commit the baseline");
    db.exec("ROLLBACK");
    return {};
  }
  return ids;
}

bool Store::add_baseline(std::int64_t trip_id, const std::string& by, const std::string& source, double t_s) {
  Statement s(impl_->db, "INSERT OR REPLACE INTO baseline (trip_id, marked_t, marked_by, source) VALUES (?1, ?2, ?3, ?4)");
  s.bind_int(1, trip_id).bind(2, std::optional<double>(t_s)).bind(3, by).bind(4, source);
  return s.run() || fail("cannot mark the baseline");
}

bool Store::set_setting(const std::string& key, double value) {
  Statement s(impl_->db, "INSERT OR REPLACE INTO settings (key, value) VALUES (?1, ?2)");
  s.bind(1, key).bind(2, std::optional<double>(value));
  return s.run() || fail("cannot write the setting " + key);
}

bool Store::set_setting(const std::string& key, const std::string& value) {
  Statement s(impl_->db, "INSERT OR REPLACE INTO settings (key, value) VALUES (?1, ?2)");
  s.bind(1, key).bind(2, value);
  return s.run() || fail("cannot write the setting " + key);
}

std::optional<double> Store::setting_number(const std::string& key) {
  Statement s(impl_->db, "SELECT value FROM settings WHERE key = ?1 AND typeof(value) IN ('real', 'integer')");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return s.real(0);
}

std::optional<std::string> Store::setting_text(const std::string& key) {
  Statement s(impl_->db, "SELECT value FROM settings WHERE key = ?1");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::int64_t Store::used_bytes() {
  Database& db = impl_->db;
  const auto pages = db.query_int("PRAGMA page_count").value_or(0);
  const auto free = db.query_int("PRAGMA freelist_count").value_or(0);
  const auto size = db.query_int("PRAGMA page_size").value_or(0);
  return (pages - free) * size;
}

std::optional<RetentionResult> Store::apply_retention(const RetentionOptions& o, double now_s) {
  Database& db = impl_->db;
  RetentionResult result;
  const std::int64_t before_events = db.query_int("SELECT count(*) FROM alarm_events").value_or(0);
  if (!db.exec("BEGIN IMMEDIATE")) return fail("retention"), std::nullopt;
  auto abort = [&](const char* what) -> std::optional<RetentionResult> {
    fail(what);
    db.exec("ROLLBACK");
    return std::nullopt;
  };
  // Never the newest trip, never a baseline trip.
  constexpr const char* kDroppable =
      "id <> (SELECT max(id) FROM trips) AND id NOT IN (SELECT trip_id FROM baseline)";
  if (o.max_age_days) {
    Statement s(db, std::string("DELETE FROM trips WHERE end_t < ?1 AND ") + kDroppable);
    s.bind(1, std::optional<double>(now_s - *o.max_age_days * 86400.0));
    if (!s.run()) return abort("retention by age");
    result.trips_dropped += static_cast<std::size_t>(sqlite3_changes(db.handle()));
  }
  if (o.max_size_mib) {
    const double limit = *o.max_size_mib * 1024 * 1024;
    Statement oldest(db, std::string("SELECT id FROM trips WHERE ") + kDroppable + " ORDER BY id LIMIT 1");
    Statement drop(db, "DELETE FROM trips WHERE id = ?1");
    while (static_cast<double>(used_bytes()) > limit) {
      if (!oldest.step()) break;
      const auto id = oldest.integer(0);
      oldest.reset();
      drop.bind_int(1, id);
      if (!drop.run()) return abort("retention by size");
      ++result.trips_dropped;
    }
  }
  // Transitions older than the oldest trip kept (baseline trips aside) go with the trips; a
  // baseline trip keeps its own.
  if (result.trips_dropped > 0 &&
      !db.exec("DELETE FROM alarm_events WHERE t < (SELECT min(start_t) FROM trips WHERE id NOT IN "
               "(SELECT trip_id FROM baseline)) AND (trip_id IS NULL OR trip_id NOT IN (SELECT trip_id FROM baseline))"))
    return abort("retention of alarm transitions");
  if (!db.exec("COMMIT")) return abort("retention commit");
  if (result.trips_dropped > 0) {
    // Give the freed pages back to the file system, then fold the WAL into the file.
    db.exec("PRAGMA incremental_vacuum");
    db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  const std::int64_t after_events = db.query_int("SELECT count(*) FROM alarm_events").value_or(0);
  result.alarm_events_dropped = static_cast<std::size_t>(before_events - after_events);
  return result;
}

std::string Store::integrity_check() {
  Statement s(impl_->db, "PRAGMA integrity_check");
  std::string out;
  while (s.step()) {
    if (!out.empty()) out += '\n';
    out += s.text_or(0, "");
  }
  if (s.failed()) return "integrity_check failed: " + impl_->db.error();
  return out;
}

}  // namespace catenary::history
