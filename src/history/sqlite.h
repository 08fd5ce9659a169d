// A thin RAII layer over SQLite's C API for the history store (internal). Errors are values:
// every call that can fail returns false or nullopt and leaves the message in the handle.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace catenary::history::sql {

class Statement;

class Database {
 public:
  Database() = default;
  ~Database();
  Database(Database&& other) noexcept : db_(other.db_) { other.db_ = nullptr; }
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // sqlite3_open_v2 with `flags`; false and error() on failure.
  bool open(const std::string& file, int flags);
  bool is_open() const { return db_ != nullptr; }
  sqlite3* handle() const { return db_; }

  // Runs one or more statements without results.
  bool exec(std::string_view sql);
  // The first column of the first row of a query, as an integer or text.
  std::optional<std::int64_t> query_int(std::string_view sql);
  std::optional<std::string> query_text(std::string_view sql);

  // The latest error: SQLite's message (and the extended code's name).
  const std::string& error() const { return error_; }
  int error_code() const { return code_; }
  void set_error(int code);

 private:
  sqlite3* db_ = nullptr;
  std::string error_;
  int code_ = SQLITE_OK;
};

class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool ok() const { return stmt_ != nullptr; }

  // Binds by 1-based index; nullopt binds NULL.
  Statement& bind(int i, std::optional<double> v);
  Statement& bind(int i, std::optional<std::string> v);
  Statement& bind(int i, const char* v) { return bind(i, v ? std::optional<std::string>(v) : std::nullopt); }
  Statement& bind_int(int i, std::optional<std::int64_t> v);

  // SQLITE_ROW: true; SQLITE_DONE: false (done() then says so); an error: false, failed().
  bool step();
  bool done() const { return state_ == SQLITE_DONE; }
  bool failed() const { return stmt_ == nullptr || (state_ != SQLITE_ROW && state_ != SQLITE_DONE && state_ != SQLITE_OK); }
  // step() once, expecting SQLITE_DONE; then reset for reuse.
  bool run();
  void reset();

  std::optional<double> real(int col) const;
  std::optional<std::int64_t> integer(int col) const;
  std::optional<std::string> text(int col) const;
  std::string text_or(int col, const std::string& fallback) const { return text(col).value_or(fallback); }

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
  int state_ = SQLITE_OK;
};

}  // namespace catenary::history::sql
