// catenary-watch: shows what catenaryd publishes, for a person: each alarm transition as it
// happens (raised, escalated, cleared, acknowledged, shelved, suppressed ...) with its value
// and how it was decided, and on exit a table of the alarm states. --from reads a replay
// output or a recorded log instead of a broker. Exit codes: 0 ok, 1 no connection, 2 usage
// error or a bad line in --from's file.
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include <fstream>

#include "broker_options.h"
#include "catenary/mqtt/client.h"
#include "catenary/wire/recorded_log.h"
#include "cli.h"

namespace {

using nlohmann::json;

volatile std::sig_atomic_t g_stop = 0;
bool g_wall_column = true;  // live: the wall clock a transition arrived; from a file: none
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

std::string num(const json& j, const char* key, const std::string& unit) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g%s%s", it->get<double>(), unit.empty() ? "" : " ", unit.c_str());
  return buf;
}

// The value as a person reads it: a yes/no condition as present/absent, else number and unit.
std::string value_text(const json& j) {
  const auto it = j.find("value");
  if (j.value("boolean", false) && it != j.end() && it->is_number())
    return it->get<double>() >= 0.5 ? "present" : "absent";
  return num(j, "value", str(j, "unit"));
}

std::string limit_text(const json& j) {
  if (j.value("boolean", false)) return "-";
  return num(j, "limit", str(j, "unit"));
}

// "warning", or "critical → warning" when the severity changed.
std::string severity_text(const json& t) {
  const std::string from = str(t, "from_severity"), to = str(t, "severity");
  if (from.empty() || from == to) return to;
  return from + " → " + to;
}

std::string wall_clock_now() {
  return clock_text(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
}

// Two lines per transition: when (the wall clock it arrived, and the data's event time), what
// it did, its severity, the alarm and its value; then why (how it was decided) and the message.
void print_transition(const json& t) {
  std::string what = str(t, "what");  // the service says what it did; older ones did not
  if (what.empty()) what = str(t, "cause") + ": " + str(t, "from") + " → " + str(t, "to");
  if (str(t, "cause") == "suppress") what = "suppressed because";
  const double when = t.contains("t") && t["t"].is_number() ? t["t"].get<double>() : 0;
  std::printf("%s%-9s  #%-5s %-24s %-20s %-26s %10s\n", g_wall_column ? (wall_clock_now() + "  ").c_str() : "",
              clock_text(when).c_str(),
              t.contains("id") ? t["id"].dump().c_str() : "?", what.c_str(), severity_text(t).c_str(),
              (str(t, "type") + "/" + str(t, "subject")).c_str(), value_text(t).c_str());
  const std::string reason = str(t, "reason"), message = str(t, "message");
  std::string why = reason;
  if (!message.empty() && message != reason) why += (why.empty() ? "" : " | ") + message;
  if (!why.empty()) std::printf("%-*s why: %s\n", g_wall_column ? 28 : 18, "", why.c_str());
  std::fflush(stdout);
}

// The test that decided the present state, without the value it saw then ("≥ 100 mm; now
// 129 mm" -> "≥ 100 mm"): the table's value column has the current one (docs/alarms.md).
std::string decided_by(const json& s) {
  std::string why = str(s, "reason");
  if (const auto p = why.find("; now "); p != std::string::npos) why.erase(p);
  return why;
}

void print_table(const std::map<std::string, json>& states, bool all) {
  std::printf("\n%-28s %-12s %-9s %12s %16s  %-8s  %s\n", "alarm", "state", "severity", "value",
              "limit (severity)", "since", "decided by");
  size_t shown = 0;
  for (const auto& [id, s] : states) {
    const bool active = s.value("active", false);
    const bool is_normal = !active && str(s, "state") == "normal";
    if (!all && is_normal) continue;
    const double since = s.contains("since") && s["since"].is_number() ? s["since"].get<double>() : 0;
    std::printf("%-28s %-12s %-9s %12s %16s  %-8s  %s\n", id.c_str(), str(s, "state").c_str(),
                str(s, "severity").c_str(), value_text(s).c_str(), limit_text(s).c_str(),
                since > 0 ? clock_text(since).c_str() : "-", decided_by(s).c_str());
    ++shown;
  }
  if (!shown) std::printf("(no alarm active or awaiting acknowledgement)\n");
  std::printf("%zu alarms known, %zu shown", states.size(), shown);
  if (shown < states.size())
    std::printf(" (%zu left out: normal, nothing to acknowledge; --all lists them)", states.size() - shown);
  std::printf(". value: the latest (an active alarm's state follows its value); limit: the threshold of the "
              "present severity (of the lowest when not active); since: event time it became active (UTC); "
              "decided by: the test that set the present state\n");
  std::fflush(stdout);
}

void print_header() {
  std::printf("%s%-9s  %-6s %-24s %-20s %-26s %10s\n", g_wall_column ? "wall UTC  " : "", "event UTC", "#", "what",
              "severity", "alarm", "value");
}

// The alarm messages of a replay output or recorded log, as they would have arrived.
int show_file(const std::string& path, const std::string& prefix, bool all, bool table_only) {
  std::ifstream file;
  if (path != "-") {
    file.open(path, std::ios::binary);
    if (!file) {
      std::cerr << "catenary-watch: cannot open " << path << '\n';
      return 2;
    }
  }
  std::istream& in = path == "-" ? std::cin : file;
  g_wall_column = false;
  if (!table_only) print_header();
  std::map<std::string, json> states;
  size_t bad = 0;
  catenary::wire::LogReader reader(in);
  for (;;) {
    const catenary::wire::LogLine line = reader.next();
    if (line.kind == catenary::wire::LogLine::Kind::kEnd) break;
    if (line.kind != catenary::wire::LogLine::Kind::kRecord) {
      std::cerr << "catenary-watch: " << path << ": " << line.error << '\n';
      ++bad;
      continue;
    }
    const auto& m = line.record;
    const json j = json::parse(m.payload, nullptr, false);
    if (m.topic == prefix + "/event/alarm") {
      if (!table_only && j.is_object()) print_transition(j);
    } else if (m.topic.rfind(prefix + "/alarm/", 0) == 0) {
      const std::string id = m.topic.substr(prefix.size() + 7);
      if (m.payload.empty()) states.erase(id);
      else if (j.is_object()) states[id] = j;
    }
  }
  print_table(states, all);
  return bad ? 2 : 0;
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
  std::string from_file;
  app.add_option("--from", from_file,
                 "read a replay output (catenaryd --replay LOG --out FILE) or a recorded log instead of a broker; "
                 "- for stdin");
  catenary::tools::add_broker_options(app, broker);
  if (const auto exit_code = catenary::tools::parse_command_line(app, argc, argv, "catenary-watch")) return *exit_code;
  if (!from_file.empty()) return show_file(from_file, prefix, all, table_only);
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
  if (!table_only) print_header();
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
