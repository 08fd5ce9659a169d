// The identity of a state directory and of each start on it: an installation id generated at
// the first start (128 bits from getrandom(2)) and a run counter raised and saved at every
// start, both in `installation.json` in the state directory. Every event the daemon publishes
// carries them (wire/origin.h), so that (installation_id, run, id) stays unique when a state
// directory is lost, restored from an old backup or its alarms.json is damaged: the event ids
// may then start again, the pair (installation_id, run) never repeats.
//
// The rule that keeps the key unique whatever fails: the daemon publishes under a pair
// (installation_id, run) only once that pair is on disk, or under an id that exists nowhere
// else. So:
//   - no file (first start, a deleted state directory): a new id, run 1, written;
//   - a file that is not valid (bad JSON, wrong fields): kept aside as installation.json.bad,
//     a new id, run 1, written;
//   - a file that cannot be read (EIO, EACCES; not corruption, maybe transient): left as it
//     is, and this run uses a fresh id of its own (not written); the next start reads the file
//     again;
//   - the raised run cannot be written (ENOSPC, EIO, fsync): this run uses a fresh id of its
//     own (not written), as the same (id, run) could otherwise come again at the next start.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace catenary::alarm {

inline constexpr const char* kInstallationFileName = "installation.json";

struct Installation {
  std::string id;         // 32 lower-case hex digits
  std::uint64_t run = 0;  // this start: 1 for the first on the state directory
  bool created = false;   // a new id was made (and written, when persisted)
  bool persisted = false; // false: the file could not be read or written; the id is this run's alone
  std::vector<std::string> warnings;  // what went wrong, each naming the file
};

// 32 lower-case hex digits of 16 random bytes (getrandom(2), else /dev/urandom); nullopt
// with `error` when neither gives them.
std::optional<std::string> random_installation_id(std::string* error);

// Reads `<dir>/installation.json`, raises the run and saves it (atomically, fsync), or makes
// a new id as described above. nullopt with `error` only when no random id can be made.
std::optional<Installation> start_installation(const std::string& dir, std::string* error);

// The installation as saved, without changing it (for --check-config and the tests);
// nullopt when there is none or it cannot be read, with `error` saying why.
std::optional<Installation> read_installation(const std::string& dir, std::string* error);

}  // namespace catenary::alarm
