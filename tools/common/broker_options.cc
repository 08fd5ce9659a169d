#include "broker_options.h"

#include <unistd.h>

#include "catenary/mqtt/password_file.h"

namespace catenary::tools {

void add_broker_options(CLI::App& app, BrokerCli& cli) {
  const std::string g = "Broker";
  app.add_option("--host", cli.host, "broker host name or address")->group(g)->capture_default_str();
  app.add_option("--port", cli.port, "broker port (8883 is the usual TLS port)")
      ->group(g)->check(CLI::Range(1, 65535))->capture_default_str();
  app.add_option("--client-id", cli.client_id, "MQTT client id (default: <tool>-<pid>)")->group(g);
  app.add_option("--username", cli.username, "user name (default: anonymous)")->group(g);
  app.add_option("--password-file", cli.password_file, "file holding the password (one line)")
      ->group(g)->check(CLI::ExistingFile);
  app.add_option("--tls-ca", cli.tls_ca, "PEM CA bundle; enables TLS")->group(g)->check(CLI::ExistingFile);
  app.add_option("--tls-cert", cli.tls_cert, "client certificate (PEM), with --tls-key")
      ->group(g)->check(CLI::ExistingFile);
  app.add_option("--tls-key", cli.tls_key, "client key (PEM), with --tls-cert")->group(g)->check(CLI::ExistingFile);
  app.add_option("--keepalive", cli.keepalive_s, "keepalive, s")
      ->group(g)->check(CLI::Range(5, 65535))->capture_default_str();
}

std::optional<mqtt::Options> to_mqtt_options(const BrokerCli& cli, const std::string& tool_name,
                                             std::string* error) {
  mqtt::Options o;
  o.host = cli.host;
  o.port = cli.port;
  o.client_id = cli.client_id.empty() ? tool_name + "-" + std::to_string(::getpid()) : cli.client_id;
  o.keepalive_s = cli.keepalive_s;
  o.username = cli.username;
  if (!cli.password_file.empty()) {
    if (cli.username.empty()) {
      if (error) *error = "--password-file: needs --username";
      return std::nullopt;
    }
    std::string why;
    auto password = mqtt::read_password_file(cli.password_file, &why);
    if (!password) {
      if (error) *error = "--password-file: " + why;
      return std::nullopt;
    }
    o.password = *password;
  }
  if ((cli.tls_cert.empty()) != (cli.tls_key.empty())) {
    if (error) *error = "--tls-cert and --tls-key: give both or neither";
    return std::nullopt;
  }
  if (!cli.tls_ca.empty() || !cli.tls_cert.empty()) {
    o.tls.enabled = true;
    o.tls.ca_file = cli.tls_ca;
    o.tls.cert_file = cli.tls_cert;
    o.tls.key_file = cli.tls_key;
  }
  std::string why;
  if (!o.validate(&why)) {
    if (error) *error = why;
    return std::nullopt;
  }
  return o;
}

}  // namespace catenary::tools
