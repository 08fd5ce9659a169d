// The MQTT client's options from the configuration's broker section, and their check. The
// adapter's rules (mqtt::Options::validate: host, port, TLS files and pairs, ...) are the only
// ones; this names each problem by the configuration key it came from.
#pragma once

#include <string>
#include <vector>

#include "catenary/config/daemon_config.h"
#include "catenary/json/reader.h"
#include "catenary/mqtt/client.h"

namespace catenary::daemon {

// The options the broker section gives: host, port, client id, keepalive, credentials (the
// username; the password is read by complete_client_options), session expiry, reconnect
// backoff, payload limit, TLS. No will, subscriptions or password yet.
mqtt::Options client_options(const config::BrokerConfig& broker);

// Empty when the secret file `path` (a password, a TLS private key) is readable or writable by
// its owner only; otherwise what is wrong and the fix ("chmod 600 ...", or LoadCredential=),
// naming it as `what`. A file that cannot be examined is left to the reader's message.
std::string secret_file_problem(const std::string& path, const std::string& what);

// The password: from `password_file` when set; otherwise, when options.username is set and
// systemd passed credentials, from the credential `mqtt-password`; otherwise none. False
// with `error` when a file cannot be read or is open to group or others
// (secret_file_problem).
bool load_password(mqtt::Options& options, const std::string& password_file, std::string* error);

// Adds what the file does not hold: the password (broker.password_file, or the systemd
// credential `mqtt-password` when a username is configured and systemd passed credentials),
// the status will and online payload on `status_topic`, and the subscriptions (QoS 1; the
// one equal to `command_filter` with retain handling "do not send": a retained command is
// never delivered to the service). False with `error` when the password cannot be read, or
// the password or the TLS key file is open to group or others.
bool complete_client_options(mqtt::Options& options, const config::BrokerConfig& broker,
                             const std::string& status_topic, const std::vector<std::string>& subscriptions,
                             double now_s, std::string* error, const std::string& command_filter = {});

// mqtt::Options::validate on `options`, each problem added to `problems` at its key path
// below /broker (e.g. "/broker/tls/ca_file: ..."). True when there was none.
bool check_client_options(const mqtt::Options& options, json::Problems& problems);

// The retained payloads on <prefix>/status: {"state":"offline","version"} (the will and a
// clean stop) and {"state":"online","version","since"}.
std::string offline_status_payload();
std::string online_status_payload(double since_s);

}  // namespace catenary::daemon
