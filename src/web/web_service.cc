#include "catenary/web/web_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "catenary/alarm/alarm_id.h"
#include "catenary/mqtt/client.h"
#include "catenary/daemon/broker_options.h"
#include "catenary/mqtt/password_file.h"
#include "catenary/web/auth.h"
#include "catenary/web/curve_worker.h"
#include "catenary/web/live_store.h"
#include "catenary/web/page_views.h"
#include "catenary/web/trip_history.h"
#include "catenary/history/trips_document.h"
#include "catenary/wire/topics.h"

// Last: it brings <resolv.h>, whose `#define _res` breaks Eigen's templates included after it.
#include <httplib.h>

#ifndef CATENARY_VERSION
#define CATENARY_VERSION "0"
#endif

namespace catenary::web {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kCookie = "catenary_web_session";
constexpr std::size_t kMaxBodyBytes = 16 * 1024;  // every API body is a few hundred bytes
constexpr int kMaxConcurrentLogins = 4;           // each may sleep login_failure_delay_s

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(dump(body), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& reason) {
  send_json(res, status, {{"error", reason}});
}

// One Content-Length, of digits only (RFC 9112 6.3: anything else is an error). The library
// reads the first one as a number, 0 when it is not one, and would then take the body for
// the next request.
bool valid_content_length(const httplib::Request& req) {
  if (req.get_header_value_count("Content-Length") != 1) return false;
  const std::string v = req.get_header_value("Content-Length");
  return !v.empty() && v.size() <= 18 && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Why a POST is refused before its handler, or nothing: its body must be JSON, and it must
// come from this server's own page.
std::optional<std::pair<int, std::string>> post_refusal(const httplib::Request& req) {
  // A form of another site cannot send JSON without a CORS preflight, which this server never
  // answers; the Origin, when sent, must be this server.
  const std::string type = req.get_header_value("Content-Type");
  if (type.rfind("application/json", 0) != 0) return std::pair(415, std::string("POST bodies must be application/json"));
  const std::string origin = req.get_header_value("Origin");
  if (!origin.empty() && origin != "http://" + req.get_header_value("Host") &&
      origin != "https://" + req.get_header_value("Host"))
    return std::pair(403, "cross-origin request refused (Origin " + origin + ")");
  return std::nullopt;
}

std::optional<std::string> read_file(const std::string& path, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot be read: " + std::strerror(errno);
    return std::nullopt;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string cookie_value(const httplib::Request& req, const std::string& name) {
  for (size_t i = 0; i < req.get_header_value_count("Cookie"); ++i) {
    const std::string header = req.get_header_value("Cookie", i);
    size_t pos = 0;
    while (pos < header.size()) {
      size_t end = header.find(';', pos);
      if (end == std::string::npos) end = header.size();
      std::string part = header.substr(pos, end - pos);
      const size_t first = part.find_first_not_of(' ');
      part = first == std::string::npos ? "" : part.substr(first);
      if (part.rfind(name + "=", 0) == 0) return part.substr(name.size() + 1);
      pos = end + 1;
    }
  }
  return {};
}

}  // namespace

// Named, not anonymous: WebService::Impl (external linkage) holds a map of them.
struct StaticFile {
  std::string content;
  std::string type;
};

struct WebService::Impl {
  WebServiceConfig config;
  std::shared_ptr<spdlog::logger> log;
  LiveStore store;
  CurveWorker curves;
  PageViews views;
  SessionTable sessions;
  std::unique_ptr<TripHistory> history;
  std::map<std::string, StaticFile> files;  // by URL path
  mutable std::mutex users_mu;
  std::shared_ptr<const UserTable> users;
  std::string users_source;  // the file or credential they came from ("" : none)
  std::unique_ptr<mqtt::MqttClient> client;
  httplib::Server server;
  std::thread http_thread;
  int bound_port = 0;
  std::atomic<bool> stopping{false};
  std::atomic<int> streams{0};
  std::atomic<int> logins{0};
  std::atomic<std::uint64_t> requests{0};

  explicit Impl(WebServiceConfig c, std::shared_ptr<spdlog::logger> l)
      : config(std::move(c)),
        log(std::move(l)),
        store(config.daemon.monitor.topic_prefix, config.web.history_s),
        views(config.daemon, config.web, store, curves),
        sessions(config.web.session_lifetime_s),
        history(make_trip_history(!config.web.history_db.empty() ? config.web.history_db
                                  : config.daemon.history.enabled ? config.daemon.history.path
                                                                  : std::string())) {}

  std::shared_ptr<const UserTable> current_users() const {
    std::lock_guard lock(users_mu);
    return users;
  }
  bool read_only() const {
    auto u = current_users();
    return !u || u->empty();
  }

  bool load_users(std::string* error);
  bool load_files(std::string* error);
  void routes();
  mqtt::Options mqtt_options(std::string* error) const;

  std::optional<Session> session_of(const httplib::Request& req) {
    const std::string id = cookie_value(req, kCookie);
    if (id.empty()) return std::nullopt;
    return sessions.find(id, now_s());
  }
  json session_json(const std::optional<Session>& s) const {
    return {{"read_only", read_only()}, {"user", s ? json(s->user) : json()},
            {"csrf_token", s ? json(s->csrf_token) : json()}, {"expires", s ? json(s->expires_s) : json()},
            {"login_failure_delay_s", config.web.login_failure_delay_s}};
  }
  json state_json() {
    std::uint64_t seq = 0;
    json topics = store.latest(0, &seq);
    return {{"prefix", config.daemon.monitor.topic_prefix}, {"version", CATENARY_VERSION},
            {"hoist", hoist_summary(config.daemon)}, {"seq", seq}, {"topics", std::move(topics)},
            {"events", store.events_after(0)}, {"history", store.history()}, {"views", views.views(now_s())},
            {"mqtt", {{"connected", client && client->connected()}}},
            {"push_interval_s", config.web.push_interval_s}, {"history_s", config.web.history_s}};
  }

  // GET /api/history: the database file when it can be read (newest, and while the broker is
  // away); else the history/trips document catenaryd last published, which is how a page
  // running as another user (catenary-web.service) gets it; else why there is neither.
  json trip_history() const {
    json from_file = history->trips(history::kDocumentTrips);
    if (from_file.value("available", false)) return from_file;
    auto doc = store.trips_document();
    if (!doc) return from_file;
    (*doc)["source"] = "broker";
    (*doc)["file_reason"] = from_file.value("reason", "");
    return *doc;
  }

  void login(const httplib::Request& req, httplib::Response& res);
  void command(const httplib::Request& req, httplib::Response& res, const std::string& name);
  void events(const httplib::Request& req, httplib::Response& res);
  // The request's body as a JSON object with only `allowed` keys; false with a 400 sent.
  bool body_object(const httplib::Request& req, httplib::Response& res, const std::vector<std::string>& allowed,
                   json* out);
};

bool WebService::Impl::load_users(std::string* error) {
  std::string source = config.web.users_file;
  if (source.empty()) {
    std::string why;
    if (auto path = mqtt::credential_path("web-users", &why); path && fs::exists(*path)) source = *path;
  }
  if (source.empty()) {
    std::lock_guard lock(users_mu);
    users = std::make_shared<UserTable>();
    users_source.clear();
    return true;
  }
  auto table = UserTable::load(source, error);
  if (!table) return false;
  std::lock_guard lock(users_mu);
  users = std::make_shared<UserTable>(std::move(*table));
  users_source = source;
  return true;
}

bool WebService::Impl::load_files(std::string* error) {
  const std::vector<std::tuple<std::string, std::string, std::string>> list = {
      {"/", config.web.static_dir + "/index.html", "text/html; charset=utf-8"},
      {"/app.js", config.web.static_dir + "/app.js", "text/javascript; charset=utf-8"},
      {"/style.css", config.web.static_dir + "/style.css", "text/css; charset=utf-8"},
      {"/favicon.svg", config.web.static_dir + "/favicon.svg", "image/svg+xml"},
      {"/chart.js/chart.min.js", config.web.chartjs_dir + "/chart.min.js", "text/javascript; charset=utf-8"},
  };
  for (const auto& [url, path, type] : list) {
    auto content = read_file(path, error);
    if (!content) return false;
    files[url] = StaticFile{std::move(*content), type};
  }
  files["/index.html"] = files["/"];
  return true;
}

mqtt::Options WebService::Impl::mqtt_options(std::string* error) const {
  mqtt::Options o = daemon::client_options(config.daemon.broker);
  o.client_id = config.web.client_id;
  o.session_expiry_s = 0;  // nothing to keep: the retained states come again at every connect
  o.will.reset();
  o.online_payload.clear();
  o.inbox_capacity = 1000;
  const std::string& p = config.daemon.monitor.topic_prefix;
  // What catenaryd publishes, not the sensor streams below the same prefix (thousands of
  // samples a second the page never shows).
  o.subscriptions = {{p + "/status", 1}, {p + "/alarm/#", 1}, {p + "/event/#", 1},
                     {p + "/prediction/#", 1}, {p + "/estimate/#", 0}, {p + "/" + std::string(wire::kHistoryTripsPath), 1}};
  std::string password_file = config.daemon.broker.password_file;
  if (config.web.broker_override) {
    o.username = config.web.broker_username;
    o.password.clear();
    password_file = config.web.broker_password_file;
  }
  if (!daemon::load_password(o, password_file, error)) return {};
  return o;
}

bool WebService::Impl::body_object(const httplib::Request& req, httplib::Response& res,
                                   const std::vector<std::string>& allowed, json* out) {
  std::string error;
  auto doc = catenary::json::parse_text(req.body, &error);
  if (!doc) {
    send_error(res, 400, "the body is not JSON: " + error);
    return false;
  }
  if (!doc->is_object()) {
    send_error(res, 400, "the body must be a JSON object");
    return false;
  }
  for (const auto& [key, value] : doc->items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
      send_error(res, 400, "unknown field \"" + key + "\" (expected " + list + ")");
      return false;
    }
  }
  *out = std::move(*doc);
  return true;
}

void WebService::Impl::login(const httplib::Request& req, httplib::Response& res) {
  const auto table = current_users();
  if (!table || table->empty()) return send_error(res, 403, "read-only: no users are configured");
  json body;
  if (!body_object(req, res, {"user", "password"}, &body)) return;
  if (!body.contains("user") || !body["user"].is_string() || !body.contains("password") ||
      !body["password"].is_string())
    return send_error(res, 400, "expected {\"user\": string, \"password\": string}");
  const std::string user = body["user"].get<std::string>();
  const std::string password = body["password"].get<std::string>();
  if (user.size() > 64 || password.size() > 1024)
    return send_error(res, 400, "user name longer than 64 or password longer than 1024 bytes");
  if (logins.fetch_add(1) >= kMaxConcurrentLogins) {
    --logins;
    return send_error(res, 429, "too many logins at once; try again");
  }
  const bool ok = table->verify(user, password);
  if (!ok) {
    // Every wrong guess costs the guesser this long (and at most kMaxConcurrentLogins run).
    std::this_thread::sleep_for(std::chrono::duration<double>(config.web.login_failure_delay_s));
    --logins;
    log->warn("login refused for \"{}\" from {}", valid_user_name(user) ? user : "(invalid name)", req.remote_addr);
    return send_error(res, 401, "wrong user name or password");
  }
  --logins;
  const Session s = sessions.create(user, now_s());
  std::string cookie = std::string(kCookie) + "=" + s.id + "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" +
                       std::to_string(static_cast<long>(config.web.session_lifetime_s));
  if (config.web.cookie_secure) cookie += "; Secure";
  res.set_header("Set-Cookie", cookie);
  log->info("login: \"{}\" from {}", user, req.remote_addr);
  send_json(res, 200, session_json(s));
}

void WebService::Impl::command(const httplib::Request& req, httplib::Response& res, const std::string& name) {
  if (read_only()) return send_error(res, 403, "read-only: no users are configured");
  const auto s = session_of(req);
  if (!s) return send_error(res, 401, "not logged in (or the session expired)");
  if (!same_secret(req.get_header_value("X-CSRF-Token"), s->csrf_token))
    return send_error(res, 403, "missing or wrong X-CSRF-Token header");
  json body;
  const bool shelve = name == "alarm/shelve";
  if (!body_object(req, res, shelve ? std::vector<std::string>{"alarm", "duration_s"} : std::vector<std::string>{"alarm"},
                   &body))
    return;
  if (!body.contains("alarm") || !body["alarm"].is_string())
    return send_error(res, 400, "\"alarm\" must name the alarm as \"<type>/<subject>\"");
  std::string error;
  const auto id = alarm::parse_id(body["alarm"].get<std::string>(), &error);
  if (!id) return send_error(res, 400, "\"alarm\": " + error);
  json payload = {{"alarm", id->text()}, {"by", s->user}};
  if (shelve) {
    const auto d = body.find("duration_s");
    if (d == body.end() || !d->is_number() || !(d->get<double>() > 0) || !(d->get<double>() <= 7 * 86400.0))
      return send_error(res, 400, "\"duration_s\" must be a number of seconds in (0, 604800]");
    payload["duration_s"] = d->get<double>();
  }
  if (!client || !client->connected()) return send_error(res, 503, "not connected to the broker");
  const std::uint64_t after = store.event_count();
  const auto r = client->publish(config.daemon.monitor.topic_prefix + "/cmd/" + name, dump(payload), 1, false);
  if (!r.accepted()) return send_error(res, 503, "the command was not sent: " + r.error);
  log->info("\"{}\": {} {}", s->user, name, id->text());
  const auto reply = store.wait_command_reply(
      name, id->text(), after, std::chrono::milliseconds(static_cast<long>(1000 * config.web.command_timeout_s)));
  if (!reply) {
    char text[160];
    std::snprintf(text, sizeof text, "sent, but no reply from catenaryd within %.1f s (is it running?)",
                  config.web.command_timeout_s);
    return send_json(res, 504, {{"sent", true}, {"error", text}});
  }
  send_json(res, 200, {{"sent", true}, {"command", payload}, {"reply", *reply}});
}

void WebService::Impl::events(const httplib::Request&, httplib::Response& res) {
  if (streams.fetch_add(1) >= config.web.max_event_streams) {
    --streams;
    return send_error(res, 503, "too many open event streams (max_event_streams)");
  }
  struct StreamState {
    std::uint64_t seq = 0;
    std::uint64_t events = 0;
    std::string views;
    bool first = true;
  };
  auto st = std::make_shared<StreamState>();
  st->seq = store.sequence();
  st->events = store.event_count();
  res.set_header("Cache-Control", "no-store");
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, st](size_t, httplib::DataSink& sink) {
        if (!st->first) {
          // Waits one push interval in slices, so that a stop or a gone client ends it soon.
          const auto until = std::chrono::steady_clock::now() +
                             std::chrono::duration<double>(config.web.push_interval_s);
          while (std::chrono::steady_clock::now() < until) {
            if (stopping || !sink.is_writable()) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
          }
        }
        if (stopping) return false;
        std::string chunk;
        if (st->first) chunk = "retry: 2000\n\n";
        st->first = false;
        std::uint64_t seq = 0;
        json update = {{"topics", store.latest(st->seq, &seq)}, {"events", store.events_after(st->events)},
                       {"mqtt", {{"connected", client && client->connected()}}}};
        update["history"] = store.history_between(st->seq, seq);
        st->seq = seq;
        if (!update["events"].empty()) st->events = update["events"].back()["n"].get<std::uint64_t>();
        update["seq"] = seq;
        update["t"] = now_s();
        std::string v = dump(views.views(now_s()));
        if (v != st->views) {
          update["views"] = json::parse(v);
          st->views = std::move(v);
        }
        chunk += "event: update\ndata: " + dump(update) + "\n\n";
        return sink.write(chunk.data(), chunk.size());
      },
      [this](bool) { --streams; });
}

void WebService::Impl::routes() {
  using httplib::Request;
  using httplib::Response;
  server.new_task_queue = [n = static_cast<size_t>(config.web.max_event_streams + 8)] {
    return new httplib::ThreadPool(n);
  };
  server.set_payload_max_length(kMaxBodyBytes);
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  server.set_keep_alive_max_count(100);
  server.set_default_headers({
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "no-referrer"},
      {"X-Frame-Options", "DENY"},
      {"Cross-Origin-Resource-Policy", "same-origin"},
      {"Content-Security-Policy",
       "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'; "
       "base-uri 'none'; form-action 'none'; frame-ancestors 'none'"},
  });
  // A request refused here is answered before its body is read, and on a kept-alive connection
  // the unread body would be read as the next request: a request smuggled past these checks
  // (a form of another site can POST any text). So a request whose body the server reads (POST,
  // PUT, PATCH, DELETE: at most kMaxBodyBytes, more is 413) is refused only once it is read: a
  // POST in its handler (`post` below), the others by the catch-all handlers at the end. A POST
  // must give its body's length: the library would read a chunked body, or one without a
  // length up to the end of the stream, with no bound (and no browser sends either).
  server.set_pre_routing_handler([this](const Request& req, Response& res) {
    ++requests;
    if (req.method == "GET" || req.method == "HEAD") return httplib::Server::HandlerResponse::Unhandled;
    if (req.method == "POST" && (req.has_header("Transfer-Encoding") || !req.has_header("Content-Length"))) {
      send_error(res, 411, "a POST needs a Content-Length (no chunked bodies)");
      return httplib::Server::HandlerResponse::Handled;
    }
    const bool read_body = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                           req.method == "DELETE";
    if (read_body && req.has_header("Content-Length") && !valid_content_length(req)) {
      send_error(res, 400, "malformed Content-Length");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (read_body && !req.has_header("Transfer-Encoding") && req.get_header_value<uint64_t>("Content-Length") > 0)
      return httplib::Server::HandlerResponse::Unhandled;
    if (req.method == "POST") {
      const auto refusal = post_refusal(req);
      if (!refusal) return httplib::Server::HandlerResponse::Unhandled;
      send_error(res, refusal->first, refusal->second);
    } else {
      send_error(res, 405, "method " + req.method + " not allowed");
    }
    return httplib::Server::HandlerResponse::Handled;
  });
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    std::string reason = res.status == 404   ? "not found: " + req.path
                         : res.status == 413 ? "request body larger than 16384 bytes"
                         : res.status == 414 ? "request URI too long"
                                             : "bad request";
    send_error(res, res.status, reason);
    return httplib::Server::HandlerResponse::Handled;
  }));
  server.set_exception_handler([this](const Request& req, Response& res, std::exception_ptr ep) {
    std::string what = "unknown";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    log->error("{} {}: {}", req.method, req.path, what);
    send_error(res, 500, "internal error");
  });
  server.set_logger([this](const Request& req, const Response& res) {
    log->debug("{} {} {} {}", req.remote_addr, req.method, req.path, res.status);
  });

  for (const auto& [url, file] : files) {
    // Routes are regular expressions: the file names' dots must match dots only.
    std::string pattern;
    for (char ch : url) pattern += ch == '.' ? std::string("\\.") : std::string(1, ch);
    server.Get(pattern, [this, u = url](const Request&, Response& res) {
      const StaticFile& f = files.at(u);
      res.set_header("Cache-Control", "no-cache");
      res.set_content(f.content, f.type.c_str());
    });
  }
  server.Get("/api/state", [this](const Request&, Response& res) {
    res.set_header("Cache-Control", "no-store");
    send_json(res, 200, state_json());
  });
  server.Get("/api/session", [this](const Request& req, Response& res) {
    res.set_header("Cache-Control", "no-store");
    send_json(res, 200, session_json(session_of(req)));
  });
  server.Get("/api/history", [this](const Request&, Response& res) { send_json(res, 200, trip_history()); });
  server.Get("/api/events", [this](const Request& req, Response& res) { events(req, res); });
  // Every POST handler: the body, read by now, must be JSON from this server's page.
  const auto post = [this](const std::string& pattern, httplib::Server::Handler handler) {
    server.Post(pattern, [handler = std::move(handler)](const Request& req, Response& res) {
      if (const auto refusal = post_refusal(req)) return send_error(res, refusal->first, refusal->second);
      handler(req, res);
    });
  };
  post("/api/login", [this](const Request& req, Response& res) { login(req, res); });
  post("/api/logout", [this](const Request& req, Response& res) {
    const auto s = session_of(req);
    if (!s) return send_error(res, 401, "not logged in");
    if (!same_secret(req.get_header_value("X-CSRF-Token"), s->csrf_token))
      return send_error(res, 403, "missing or wrong X-CSRF-Token header");
    sessions.remove(s->id);
    res.set_header("Set-Cookie", std::string(kCookie) + "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0");
    send_json(res, 200, session_json(std::nullopt));
  });
  for (const std::string name : {"alarm/ack", "alarm/shelve", "alarm/unshelve"})
    post("/api/" + name, [this, name](const Request& req, Response& res) { command(req, res, name); });
  // Known paths with the wrong method, then anything else below /api/.
  post(R"(/api/(state|session|history|events))", [](const Request& req, Response& res) {
    send_error(res, 405, "method POST not allowed on " + req.path);
  });
  server.Get(R"(/api/(login|logout|alarm/ack|alarm/shelve|alarm/unshelve))", [](const Request& req, Response& res) {
    send_error(res, 405, "method GET not allowed on " + req.path + " (POST)");
  });
  // PUT, PATCH and DELETE with a body, read by now (without one, the pre-routing handler
  // answers).
  const auto not_allowed = [](const Request& req, Response& res) {
    send_error(res, 405, "method " + req.method + " not allowed");
  };
  server.Put(".*", not_allowed);
  server.Patch(".*", not_allowed);
  server.Delete(".*", not_allowed);
}

WebService::WebService(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<WebService> WebService::create(WebServiceConfig config, std::shared_ptr<spdlog::logger> logger,
                                               std::string* error) {
  if (!logger) logger = spdlog::default_logger();
  auto impl = std::make_unique<Impl>(std::move(config), std::move(logger));
  if (!impl->load_users(error) || !impl->load_files(error)) return nullptr;
  std::string why;
  mqtt::Options o = impl->mqtt_options(&why);
  if (o.host.empty()) {
    *error = why.empty() ? "no broker configured" : why;
    return nullptr;
  }
  if (!o.validate(&why)) {
    *error = "broker options: " + why;
    return nullptr;
  }
  impl->client = std::make_unique<mqtt::MqttClient>(
      o,
      mqtt::Handlers{.on_connected = [l = impl->log](bool) { l->info("connected to the broker"); },
                     .on_disconnected = [l = impl->log](int rc) { l->warn("connection to the broker lost ({})", rc); },
                     .on_delivered = {},
                     .on_message = [s = &impl->store](mqtt::Message&& m) { s->on_message(m.topic, m.payload, now_s()); },
                     .on_dropped = [l = impl->log](const mqtt::Dropped& d) {
                       l->warn("dropped a message on {}: {}", d.topic, d.reason);
                     },
                     .on_subscribed = {},
                     .before_connect = {}},
      impl->log);
  impl->routes();
  return std::unique_ptr<WebService>(new WebService(std::move(impl)));
}

WebService::~WebService() { stop(); }

bool WebService::start(std::string* error) {
  Impl& m = *impl_;
  if (!m.server.bind_to_port(m.config.web.listen_address, m.config.web.port)) {
    *error = "cannot listen on " + m.config.web.listen_address + ":" + std::to_string(m.config.web.port) + ": " +
             std::strerror(errno);
    return false;
  }
  m.bound_port = m.config.web.port;
  if (!m.client->start(error)) return false;
  m.http_thread = std::thread([&m] { m.server.listen_after_bind(); });
  std::string users;
  {
    std::lock_guard lock(m.users_mu);
    users = m.users && !m.users->empty()
                ? std::to_string(m.users->size()) + " users from " + m.users_source
                : std::string("no users: read-only");
  }
  m.log->info("serving http://{}:{}/ ({}), broker {}:{}, prefix {}", m.config.web.listen_address, m.bound_port, users,
              m.config.daemon.broker.host, m.config.daemon.broker.port, m.config.daemon.monitor.topic_prefix);
  return true;
}

void WebService::stop() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  m.server.stop();
  if (m.http_thread.joinable()) m.http_thread.join();
  if (m.client) m.client->stop();
}

int WebService::port() const { return impl_->bound_port; }
bool WebService::http_running() const { return impl_->server.is_running(); }
std::uint64_t WebService::mqtt_progress() const { return impl_->client ? impl_->client->progress() : 0; }

std::string WebService::status_line() const {
  const Impl& m = *impl_;
  const StoreCounters c = m.store.counters();
  return std::string(m.client && m.client->connected() ? "connected" : "not connected") + ", " +
         std::to_string(c.messages) + " messages, " + std::to_string(m.requests.load()) + " requests, " +
         std::to_string(m.streams.load()) + " event streams, " + std::to_string(m.sessions.size()) + " sessions";
}

bool WebService::reload_users(std::string* error) {
  if (!impl_->load_users(error)) return false;
  impl_->log->info("users read again from {}", impl_->users_source.empty() ? "(none: read-only)" : impl_->users_source);
  return true;
}

}  // namespace catenary::web
