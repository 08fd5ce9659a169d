// The daemon's log: spdlog to stderr, in the journal's form under systemd.
#pragma once

#include <memory>
#include <string>

namespace spdlog {
class logger;
}

namespace catenary::daemon {

// True when run by systemd (JOURNAL_STREAM or INVOCATION_ID set).
bool under_systemd();

// The logger every part of the daemon uses: stderr; without timestamps and with sd-daemon
// priority prefixes ("<3>") when run by systemd, which adds its own; with timestamps
// otherwise. `level` as in the configuration ("info", ...).
std::shared_ptr<spdlog::logger> make_logger(const std::string& level);

}  // namespace catenary::daemon
