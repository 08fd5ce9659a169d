// Process-wide libmosquitto setup (internal to catenary_mqtt).
#pragma once

namespace catenary::mqtt::detail {

// Calls mosquitto_lib_init() once per process (mosquitto_lib_cleanup() runs at exit) and
// ignores SIGPIPE once: libmosquitto 2.0.11 does that in mosquitto_new(), later versions do
// not, and a write to a socket the broker closed must be an error code, not a dead process.
// Thread-safe; call before mosquitto_new().
void ensure_library();

}  // namespace catenary::mqtt::detail
