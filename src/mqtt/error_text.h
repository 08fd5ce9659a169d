// Readable texts for errno values and libmosquitto return codes (internal to catenary_mqtt).
#pragma once

#include <string>

namespace catenary::mqtt::detail {

// strerror(err), or "unknown system error" for 0.
std::string errno_text(int err);

// The text of a libmosquitto return code `rc` without its trailing period; for
// MOSQ_ERR_ERRNO the text of `err` (errno right after the call).
std::string mosq_error_text(int rc, int err);

}  // namespace catenary::mqtt::detail
