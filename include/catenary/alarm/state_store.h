// The engine's state on disk: one JSON file in the state directory, replaced atomically
// (temporary file, fsync, rename, fsync of the directory), so a crash leaves the old or the
// new file, never a mix.
#pragma once

#include <optional>
#include <string>

#include "catenary/alarm/alarm_engine.h"

namespace catenary::alarm {

inline constexpr const char* kStateFileName = "alarms.json";

class StateStore {
 public:
  explicit StateStore(std::string dir);

  const std::string& file() const { return file_; }

  // Durable on true; on false `error` names the file and the system error.
  bool save(const EngineSnapshot& snapshot, std::string* error) const;

  enum class LoadStatus {
    kLoaded,
    kMissing,     // no file yet (first start): not an error
    kUnreadable,  // the file is there but reading it failed (EIO, EACCES): not corruption, maybe
                  // transient; `message` names the file and the system error
    kBad,         // corrupt (not the JSON of a state): `message` names the file and what is wrong
  };
  struct LoadResult {
    LoadStatus status = LoadStatus::kMissing;
    EngineSnapshot snapshot;
    std::string message;
  };
  // Never throws; the caller decides what a bad file means (e.g. start fresh, keep it aside).
  LoadResult load() const;
  // A file load() could not read (kUnreadable) is renamed `alarms.json.unreadable-<UTC time>`:
  // a rename reads nothing, and the next save does not replace it. The new name, or nullopt
  // with `error`.
  std::optional<std::string> set_aside_unreadable(std::string* error) const;

 private:
  std::string dir_, file_;
};

}  // namespace catenary::alarm
