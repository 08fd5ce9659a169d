// catenary-watch: shows what catenaryd publishes, for a person: each alarm transition as it
// happens (raised, cleared, acknowledged, shelved) with its value and limit, and on exit a
// table of the alarm states. Exit codes: 0 ok, 1 no connection, 2 usage error.
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "broker_options.h"
#include "catenary/mqtt/client.h"
#include "cli.h"

namespace {

using nlohmann::json;

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

std::string clock_text(double epoch_s) {
  const std::time_t t = static_cast<std::time_t>(epoch_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  return buf;
}

std::string str(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::string num(const json& j, const char* key, const char* unit) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g %s", it->get<double>(), unit);
  return buf;
}

// One line per transition: what changed, severity, identity, value against limit, message.
void print_transition(const json& t) {
  const std::string to = str(t, "to"), cause = str(t, "cause");
  const char* what = "CHANGED";
  if (cause == "ack") what = "ACKED";
  else if (cause == "shelve") what = "SHELVED";
  else if (cause == "unshelve") what = "UNSHELVED";
  else if (to == "unack_active" || to == "ack_active") what = "RAISED";
  else if (to == "rtn_unack" || to == "normal") what = "CLEARED";
  else if (to == "suppressed") what = "SUPPRESSED";
  const std::string unit = str(t, "unit");
  const double when = t.contains("t") && t["t"].is_number() ? t["t"].get<double>() : 0;
  std::printf("%s  #%-5s %-10s %-8s %-26s %10s  limit %-9s %s\n", clock_text(when).c_str(),
              t.contains("id") ? t["id"].dump().c_str() : "?", what, str(t, "severity").c_str(),
              (str(t, "type") + "/" + str(t, "subject")).c_str(), num(t, "value", unit.c_str()).c_str(),
              num(t, "limit", unit.c_str()).c_str(), str(t, "message").c_str());
  std::fflush(stdout);
}

void print_table(const std::map<std::string, json>& states, bool all) {
  std::printf("\n%-28s %-12s %-9s %12s %12s  %-8s\n", "alarm", "state", "severity", "value", "limit", "since");
  size_t shown = 0;
  for (const auto& [id, s] : states) {
    const bool active = s.value("active", false);
    if (!all && !active && str(s, "state") == "normal") continue;
    const std::string unit = str(s, "unit");
    const double since = s.contains("since") && s["since"].is_number() ? s["since"].get<double>() : 0;
    std::printf("%-28s %-12s %-9s %12s %12s  %-8s\n", id.c_str(), str(s, "state").c_str(),
                str(s, "severity").c_str(), num(s, "value", unit.c_str()).c_str(),
                num(s, "limit", unit.c_str()).c_str(), since > 0 ? clock_text(since).c_str() : "-");
    ++shown;
  }
  if (!shown) std::printf("(no alarm active or awaiting acknowledgement)\n");
  std::printf("%zu alarms known, %zu shown\n", states.size(), shown);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"catenary-watch: shows catenaryd's alarm transitions as they happen and a table of alarm states"};
  std::string prefix = "catenary/yaoqiao/main";
  double duration_s = 0;
  bool all = false, table_only = false;
  catenary::tools::BrokerCli broker;
  app.set_version_flag("--version", std::string("catenary-watch ") + CATENARY_VERSION);
  app.add_option("--prefix", prefix, "the service's topic prefix")->capture_default_str();
  app.add_option("--duration", duration_s, "stop after S seconds (default: at SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--all", all, "list every alarm in the final table, normal ones too");
  app.add_flag("--table", table_only, "print only the table of retained states (after 2 s)");
  catenary::tools::add_broker_options(app, broker);
  if (const auto exit_code = catenary::tools::parse_command_line(app, argc, argv, "catenary-watch")) return *exit_code;
  if (table_only && duration_s == 0) duration_s = 2;
  std::string error;
  auto options = catenary::tools::to_mqtt_options(broker, "catenary-watch", &error);
  if (!options) {
    std::cerr << "catenary-watch: " << error << '\n';
    return 2;
  }
  options->subscriptions.push_back({prefix + "/event/alarm", 1});
  options->subscriptions.push_back({prefix + "/alarm/#", 1});
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  catenary::mqtt::MqttClient client(*options);
  if (!client.start(&error)) {
    std::cerr << "catenary-watch: " << error << '\n';
    return 2;
  }
  std::map<std::string, json> states;
  const auto start = std::chrono::steady_clock::now();
  bool ever_connected = false;
  if (!table_only)
    std::printf("%-8s  %-6s %-10s %-8s %-26s %10s  %-15s %s\n", "time", "event", "what", "severity", "alarm",
                "value", "", "message");
  while (!g_stop) {
    ever_connected = ever_connected || client.connected();
    if (duration_s > 0 && std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration_s)) break;
    auto m = client.pop_message(std::chrono::milliseconds(100));
    if (!m) continue;
    const json j = json::parse(m->payload, nullptr, false);
    if (m->topic == prefix + "/event/alarm") {
      if (!table_only && j.is_object()) print_transition(j);
    } else if (m->topic.rfind(prefix + "/alarm/", 0) == 0) {
      const std::string id = m->topic.substr(prefix.size() + 7);
      if (m->payload.empty()) states.erase(id);  // a cleared retained state
      else if (j.is_object()) states[id] = j;
    }
  }
  client.stop();
  if (!ever_connected) {
    std::cerr << "catenary-watch: never connected to " << broker.host << ":" << broker.port << '\n';
    return 1;
  }
  print_table(states, all);
  return 0;
}
