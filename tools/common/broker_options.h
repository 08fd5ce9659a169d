// The broker options shared by the log tools (catenary-replay, catenary-record) and later the
// daemon's own tools: the CLI flags and their mapping to mqtt::Options, in one place.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "catenary/mqtt/client.h"

namespace catenary::tools {

struct BrokerCli {
  std::string host = "localhost";
  int port = 1883;
  std::string client_id;      // empty: "<tool>-<pid>"
  std::string username;
  std::string password_file;  // the password, one line (never on the command line)
  std::string tls_ca;         // PEM CA bundle: enables TLS
  std::string tls_cert, tls_key;
  int keepalive_s = 30;
};

// Adds --host, --port, --client-id, --username, --password-file, --tls-ca, --tls-cert,
// --tls-key, --keepalive to `app` (group "Broker").
void add_broker_options(CLI::App& app, BrokerCli& cli);

// The client options for `cli`: TLS when --tls-ca or --tls-cert is given, the password read
// from --password-file. nullopt with `error` naming the option when something is wrong
// (options that mqtt::Options::validate refuses included).
std::optional<mqtt::Options> to_mqtt_options(const BrokerCli& cli, const std::string& tool_name,
                                             std::string* error);

}  // namespace catenary::tools
