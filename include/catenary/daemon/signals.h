// SIGTERM/SIGINT request a stop, SIGHUP a reload; the handlers only set atomic flags that the
// main loop takes. SIGPIPE is ignored.
#pragma once

namespace catenary::daemon {

void install_signal_handlers();

// True once per signal received since the last call (async-signal-safe flags).
bool take_stop_signal();
bool stop_signalled();  // without taking it
bool take_reload_signal();

}  // namespace catenary::daemon
