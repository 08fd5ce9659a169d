#include "sqlite.h"

namespace catenary::history::sql {

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (db_) sqlite3_close_v2(db_);
    db_ = other.db_;
    other.db_ = nullptr;
  }
  return *this;
}

void Database::set_error(int code) {
  code_ = code;
  error_ = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code);
}

bool Database::open(const std::string& file, int flags) {
  const int rc = sqlite3_open_v2(file.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    set_error(rc);
    if (db_) sqlite3_close_v2(db_);
    db_ = nullptr;
    return false;
  }
  sqlite3_extended_result_codes(db_, 1);
  return true;
}

bool Database::exec(std::string_view sql) {
  const std::string text(sql);
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    code_ = rc;
    error_ = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    return false;
  }
  return true;
}

std::optional<std::int64_t> Database::query_int(std::string_view sql) {
  Statement s(*this, sql);
  if (!s.ok() || !s.step()) return std::nullopt;
  return s.integer(0);
}

std::optional<std::string> Database::query_text(std::string_view sql) {
  Statement s(*this, sql);
  if (!s.ok() || !s.step()) return std::nullopt;
  return s.text(0);
}

Statement::Statement(Database& db, std::string_view sql) : db_(db) {
  const int rc = sqlite3_prepare_v2(db.handle(), sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK) {
    db.set_error(rc);
    state_ = rc;
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int i, std::optional<double> v) {
  if (stmt_) v ? sqlite3_bind_double(stmt_, i, *v) : sqlite3_bind_null(stmt_, i);
  return *this;
}

Statement& Statement::bind(int i, std::optional<std::string> v) {
  if (stmt_) {
    if (v) sqlite3_bind_text(stmt_, i, v->data(), static_cast<int>(v->size()), SQLITE_TRANSIENT);
    else sqlite3_bind_null(stmt_, i);
  }
  return *this;
}

Statement& Statement::bind_int(int i, std::optional<std::int64_t> v) {
  if (stmt_) v ? sqlite3_bind_int64(stmt_, i, *v) : sqlite3_bind_null(stmt_, i);
  return *this;
}

bool Statement::step() {
  if (!stmt_) return false;
  state_ = sqlite3_step(stmt_);
  if (state_ == SQLITE_ROW) return true;
  if (state_ != SQLITE_DONE) db_.set_error(state_);
  return false;
}

bool Statement::run() {
  step();
  const bool good = done();
  reset();
  return good;
}

void Statement::reset() {
  if (!stmt_) return;
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  state_ = SQLITE_OK;
}

std::optional<double> Statement::real(int col) const {
  if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_double(stmt_, col);
}

std::optional<std::int64_t> Statement::integer(int col) const {
  if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_int64(stmt_, col);
}

std::optional<std::string> Statement::text(int col) const {
  if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  return std::string(p ? p : "", static_cast<size_t>(sqlite3_column_bytes(stmt_, col)));
}

}  // namespace catenary::history::sql
