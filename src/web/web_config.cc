#include "catenary/web/web_config.h"

#include <filesystem>

namespace catenary::web {

namespace {

std::string resolve(const std::filesystem::path& base, const std::string& path) {
  if (path.empty()) return path;
  const std::filesystem::path p(path);
  return p.is_absolute() ? p.string() : (base / p).lexically_normal().string();
}

}  // namespace

std::optional<WebOptions> read_web_options(const nlohmann::json* section, const std::string& base_dir,
                                           const config::HoistDescription& hoist, catenary::json::Problems& problems) {
  using catenary::json::Range;
  const size_t before = problems.list().size();
  WebOptions o;
  o.static_dir = CATENARY_WEB_STATIC_DIR;
  o.client_id = "catenary-web-" + hoist.site + "-" + hoist.hoist;
  if (!section) return o;
  const std::filesystem::path base(base_dir);
  catenary::json::ObjectReader r(*section, "/web", problems);
  if (!r.valid()) return std::nullopt;
  o.listen_address = r.string("listen_address", false).value_or(o.listen_address);
  if (o.listen_address.empty()) problems.add("/web/listen_address", "expected an address, found \"\"");
  o.port = r.integer("port", 1, 65535, false).value_or(o.port);
  o.users_file = resolve(base, r.string("users_file", false).value_or(""));
  o.session_lifetime_s = r.number_or("session_lifetime_s", o.session_lifetime_s, Range::between(60, 7 * 86400.0));
  o.login_failure_delay_s = r.number_or("login_failure_delay_s", o.login_failure_delay_s, Range::between(0.1, 30));
  o.push_interval_s = r.number_or("push_interval_s", o.push_interval_s, Range::between(0.2, 2));
  o.history_s = r.number_or("history_s", o.history_s, Range::between(10, 3 * 3600.0));
  o.max_event_streams = r.integer("max_event_streams", 1, 256, false).value_or(o.max_event_streams);
  o.static_dir = resolve(base, r.string("static_dir", false).value_or(o.static_dir));
  o.chartjs_dir = resolve(base, r.string("chartjs_dir", false).value_or(o.chartjs_dir));
  o.history_db = resolve(base, r.string("history_db", false).value_or(""));
  o.curve_points = r.integer("curve_points", 3, 201, false).value_or(o.curve_points);
  o.curve_min_interval_s = r.number_or("curve_min_interval_s", o.curve_min_interval_s, Range::between(0, 86400));
  o.command_timeout_s = r.number_or("command_timeout_s", o.command_timeout_s, Range::between(0.5, 60));
  o.cookie_secure = r.boolean("cookie_secure", false).value_or(false);
  if (r.has("broker")) {
    catenary::json::ObjectReader b = r.object("broker");
    o.client_id = b.string("client_id", false).value_or(o.client_id);
    if (o.client_id.empty()) problems.add("/web/broker/client_id", "expected a client id, found \"\"");
    if (b.has("username")) {
      o.broker_override = true;
      o.broker_username = b.string("username").value_or("");
      o.broker_password_file = resolve(base, b.string("password_file", false).value_or(""));
    } else if (b.has("password_file")) {
      b.string("password_file", false);
      problems.add("/web/broker/password_file", "a password needs \"username\"");
    }
    b.finish();
  }
  r.finish();
  if (problems.list().size() != before) return std::nullopt;
  return o;
}

std::optional<WebServiceConfig> load_web_service_config(const std::string& file, std::string* error) {
  catenary::json::Problems problems;
  std::optional<WebServiceConfig> out;
  if (const auto doc = catenary::json::parse_file(file, problems, 1 << 20)) {
    const std::string base = std::filesystem::path(file).parent_path().string();
    if (auto daemon = config::read_daemon_config(*doc, base, problems)) {
      const nlohmann::json* section = doc->is_object() && doc->contains("web") ? &(*doc)["web"] : nullptr;
      if (auto web = read_web_options(section, base, daemon->monitor.hoist, problems)) {
        out = WebServiceConfig{std::move(*daemon), std::move(*web)};
        out->daemon.file = file;
      }
    }
  }
  if (!out && error) *error = problems.text(file);
  return out;
}

}  // namespace catenary::web
