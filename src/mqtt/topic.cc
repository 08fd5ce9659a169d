#include "catenary/mqtt/topic.h"

#include <mosquitto.h>

#include <string>

namespace catenary::mqtt {

bool is_valid_topic_filter(std::string_view filter) {
  return !filter.empty() && filter.size() <= 65535 &&
         mosquitto_validate_utf8(filter.data(), static_cast<int>(filter.size())) == MOSQ_ERR_SUCCESS &&
         mosquitto_sub_topic_check2(filter.data(), filter.size()) == MOSQ_ERR_SUCCESS;
}

bool is_valid_topic_name(std::string_view topic) {
  return !topic.empty() && topic.size() <= 65535 &&
         mosquitto_validate_utf8(topic.data(), static_cast<int>(topic.size())) == MOSQ_ERR_SUCCESS &&
         mosquitto_pub_topic_check2(topic.data(), topic.size()) == MOSQ_ERR_SUCCESS;
}

bool topic_matches(std::string_view filter, std::string_view topic) {
  if (!is_valid_topic_filter(filter) || !is_valid_topic_name(topic)) return false;
  // 2.0.11 ignores the lengths and reads up to a NUL: pass terminated copies.
  const std::string f(filter), t(topic);
  bool result = false;
  return mosquitto_topic_matches_sub2(f.c_str(), f.size(), t.c_str(), t.size(), &result) ==
             MOSQ_ERR_SUCCESS &&
         result;
}

}  // namespace catenary::mqtt
