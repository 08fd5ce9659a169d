#include "error_text.h"

#include <mosquitto.h>

#include <cstring>

namespace catenary::mqtt::detail {

std::string errno_text(int err) { return err ? std::strerror(err) : "unknown system error"; }

std::string mosq_error_text(int rc, int err) {
  if (rc == MOSQ_ERR_ERRNO) return errno_text(err);
  if (rc == MOSQ_ERR_KEEPALIVE) return "no answer from the broker within the keepalive";
  std::string text = mosquitto_strerror(rc);
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

}  // namespace catenary::mqtt::detail
