// catenary-web's HTTP face, black box: the built binary against a test broker (no daemon; the
// test plays catenaryd's reply where one is needed), requests from cpp-httplib's client and
// from a raw socket. Read-only without users; a wrong password refused after the delay; a
// command without the CSRF token refused, with it published carrying the operator's name;
// paths outside /api/ and the page's files 404; oversized and malformed requests 4xx; the
// service still answering afterwards; a refused request's body never taken for a request.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <httplib.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "web_support.h"

namespace catenary::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kPrefix = "catenary/yaoqiao/main";
constexpr double kLoginDelayS = 1.0;

json parse(const std::string& s) { return json::parse(s, nullptr, false); }

// A TCP connection to 127.0.0.1:port whose reads give up after wait_s (-1: none came).
int connect_loopback(int port, time_t wait_s) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{wait_s, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Sends `request` as is and returns the status code of the answer (0: none).
int raw_status(int port, const std::string& request, time_t wait_s = 5) {
  const int fd = connect_loopback(port, wait_s);
  if (fd < 0) return 0;
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  char buf[256] = {0};
  const ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
  close(fd);
  if (n < 12) return 0;
  return std::atoi(buf + 9);  // "HTTP/1.1 404 ..."
}

// The status codes of the answers in what a connection received, in order. (The answers'
// bodies are JSON and this page's files: none holds a status line.)
std::vector<int> statuses_in(const std::string& got) {
  std::vector<int> statuses;
  for (size_t at = got.find("HTTP/1.1 "); at != std::string::npos; at = got.find("HTTP/1.1 ", at + 1))
    statuses.push_back(std::atoi(got.c_str() + at + 9));
  return statuses;
}

// Sends `parts` in turn on one connection and returns the status codes of all the answers, in
// order, read until the server closes the connection (the last part asks it to). After a part
// that ends a request (`true`) it waits for one more answer before sending on: the server
// reads each request through a buffer of its own, and requests sent together can be lost.
// After one that does not, it pauses 200 ms, so that the next part comes as a read of its own.
std::vector<int> raw_exchange(int port, const std::vector<std::pair<std::string, bool>>& parts) {
  const int fd = connect_loopback(port, /*wait_s=*/15);  // past the server's 5 s read timeout
  if (fd < 0) return {};
  std::string got;
  char buf[4096];
  const auto receive = [&]() {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n > 0) got.append(buf, static_cast<size_t>(n));
    return n > 0;
  };
  for (const auto& [part, ends_request] : parts) {
    if (send(fd, part.data(), part.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(part.size())) break;
    if (!ends_request) {
      std::this_thread::sleep_for(200ms);
      continue;
    }
    const size_t answers = statuses_in(got).size();
    while (statuses_in(got).size() == answers && receive()) {
    }
  }
  while (receive()) {
  }
  close(fd);
  return statuses_in(got);
}

class WebHttp : public ::testing::Test {
 protected:
  void start(bool with_users) {
    CATENARY_REQUIRE_TOOL(MosquittoBroker::available(), "mosquitto");
    ASSERT_TRUE(broker_.start(&error_)) << error_;
    web_port_ = pick_free_port();
    // 4 s for catenaryd's reply: the test's own replier polls every 20 ms through a real broker,
    // and with the suite running two at a time on two cores a round trip has taken over 1.5 s.
    json web = {{"port", web_port_}, {"login_failure_delay_s", kLoginDelayS}, {"command_timeout_s", 4.0}};
    if (with_users) web["users_file"] = write_users(dir_.file("users"), {{"anna", "s3cret pass"}, {"bo", "other"}});
    for (const auto& [k, v] : extra_web_.items()) web[k] = v;
    const std::string tag = std::to_string(getpid());
    write_text(dir_.file("catenaryd.json"), web_test_config(broker_.port(), dir_.file("state"), tag, web).dump(2));
    web_ = std::make_unique<WebProcess>(dir_.file("catenaryd.json"), web_port_, dir_.file("web.log"));
    ASSERT_TRUE(web_->ready()) << read_text(dir_.file("web.log"));
    client_ = std::make_unique<httplib::Client>("127.0.0.1", web_port_);
    client_->set_read_timeout(10, 0);
  }
  void TearDown() override {
    if (web_) {
      EXPECT_TRUE(web_->child().running()) << "catenary-web died\n" << read_text(dir_.file("web.log"));
      web_->child().signal(SIGTERM);
      EXPECT_EQ(web_->child().wait_or_kill(10s), 0) << read_text(dir_.file("web.log"));
    }
  }
  httplib::Result post(const std::string& path, const json& body, const httplib::Headers& headers = {}) {
    return client_->Post(path.c_str(), headers, body.dump(), "application/json");
  }
  // Logs in as anna: the cookie and the CSRF token.
  std::pair<std::string, std::string> login() {
    auto r = post("/api/login", {{"user", "anna"}, {"password", "s3cret pass"}});
    if (!r || r->status != 200) return {};
    const std::string cookie = r->get_header_value("Set-Cookie");
    return {cookie.substr(0, cookie.find(';')), parse(r->body).value("csrf_token", "")};
  }

  json extra_web_ = json::object();  // more keys of the web section
  TempDir dir_{"catenary-web-http"};
  MosquittoBroker broker_;
  std::string error_;
  int web_port_ = 0;
  std::unique_ptr<WebProcess> web_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(WebHttp, WithoutUsersThePageIsReadOnly) {
  start(false);
  if (!client_) return;  // skipped, or failed to start
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<section id=\"view-alarms\""), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(page->get_header_value("X-Content-Type-Options"), "nosniff");
  auto chart = client_->Get("/chart.js/chart.min.js");
  ASSERT_TRUE(chart);
  EXPECT_EQ(chart->status, 200);
  EXPECT_GT(chart->body.size(), 100000u);  // Debian's Chart.js, not a stand-in

  auto session = client_->Get("/api/session");
  ASSERT_TRUE(session);
  EXPECT_EQ(parse(session->body)["read_only"], true);
  auto state = client_->Get("/api/state");
  ASSERT_TRUE(state);
  ASSERT_EQ(state->status, 200);
  const json s = parse(state->body);
  EXPECT_EQ(s["prefix"], kPrefix);
  EXPECT_EQ(s["hoist"]["ropes"], 4);
  EXPECT_NEAR(s["hoist"]["clear_spacing_mm"].get<double>(), 350.0, 1e-9);

  auto r = post("/api/login", {{"user", "anna"}, {"password", "x"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(parse(r->body).value("error", "").find("read-only"), std::string::npos) << r->body;
  r = post("/api/alarm/ack", {{"alarm", "collision/catenary-3-4"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  auto history = client_->Get("/api/history");
  ASSERT_TRUE(history);
  EXPECT_EQ(parse(history->body)["available"], false);
}

// Under systemd catenary-web runs as its own user and cannot open catenaryd's database
// (a 0700 state directory): the History view then shows the history/trips document
// catenaryd publishes retained after each trip, and says where it came from.
TEST_F(WebHttp, WithoutItsFileTheHistoryComesFromTheBroker) {
  extra_web_ = {{"history_db", dir_.file("not-readable.sqlite")}};
  start(false);
  if (!client_) return;
  auto before = client_->Get("/api/history");
  ASSERT_TRUE(before);
  EXPECT_EQ(parse(before->body)["available"], false) << before->body;
  const json doc = {{"available", true},
                    {"trips", {{{"id", 7}, {"start_t", 100.0}, {"end_t", 180.0}, {"ropes", json::array()},
                                {"grooves", json::array()}, {"alarms_raised", json::array()}}}},
                    {"baseline", {7}}, {"forecast", nullptr}, {"warn_trips", 10}};
  TestObserver daemon(broker_.port(), "web-http-history-" + std::to_string(getpid()));
  ASSERT_TRUE(daemon.connected(10s));
  ASSERT_EQ(daemon.publish(kPrefix + "/history/trips", doc.dump(), 1, true), 0);
  json got;
  for (auto start = Clock::now(); Clock::now() - start < 10s; std::this_thread::sleep_for(50ms)) {
    auto r = client_->Get("/api/history");
    if (r && r->status == 200 && parse(r->body).value("available", false)) {
      got = parse(r->body);
      break;
    }
  }
  ASSERT_TRUE(got.is_object()) << "the broker's history never reached /api/history";
  EXPECT_EQ(got["source"], "broker");
  EXPECT_NE(got.value("file_reason", "").find("not-readable.sqlite"), std::string::npos) << got.dump();
  ASSERT_EQ(got["trips"].size(), 1u);
  EXPECT_EQ(got["trips"][0]["id"], 7);
  EXPECT_EQ(got["baseline"], json::array({7}));
  // Not in /api/state's topics: it is the History view's, and large.
  auto state = client_->Get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_FALSE(parse(state->body)["topics"].contains("history/trips"));
  // Cleared (an empty retained message): nothing from the broker any more.
  ASSERT_EQ(daemon.publish(kPrefix + "/history/trips", "", 1, true), 0);
  bool cleared = false;
  for (auto start = Clock::now(); Clock::now() - start < 10s && !cleared; std::this_thread::sleep_for(50ms)) {
    auto r = client_->Get("/api/history");
    cleared = r && parse(r->body)["available"] == false;
  }
  EXPECT_TRUE(cleared);
}

TEST_F(WebHttp, WrongPasswordIsRefusedAfterTheDelay) {
  start(true);
  if (!client_) return;  // skipped, or failed to start
  for (const json& body : {json{{"user", "anna"}, {"password", "wrong"}}, json{{"user", "nobody"}, {"password", "x"}}}) {
    const auto t0 = Clock::now();
    auto r = post("/api/login", body);
    const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << r->body;
    EXPECT_TRUE(r->get_header_value("Set-Cookie").empty());
    // The delay is a sleep on the server: the answer can only come later, never earlier
    // (a 5 % margin for the clocks' granularity).
    EXPECT_GE(took_s, 0.95 * kLoginDelayS);
  }
  const auto t0 = Clock::now();
  auto r = post("/api/login", {{"user", "anna"}, {"password", "s3cret pass"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), kLoginDelayS);
  const std::string cookie = r->get_header_value("Set-Cookie");
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos) << cookie;
  const json s = parse(r->body);
  EXPECT_EQ(s["user"], "anna");
  EXPECT_EQ(s["csrf_token"].get<std::string>().size(), 64u);
  auto session = client_->Get("/api/session", {{"Cookie", cookie.substr(0, cookie.find(';'))}});
  ASSERT_TRUE(session);
  EXPECT_EQ(parse(session->body)["user"], "anna");
  EXPECT_EQ(parse(client_->Get("/api/session")->body)["user"], nullptr);  // no cookie, no user
}

TEST_F(WebHttp, CommandsNeedASessionAndItsCsrfTokenAndCarryTheOperator) {
  start(true);
  if (!client_) return;  // skipped, or failed to start
  TestObserver daemon(broker_.port(), "web-http-daemon-" + std::to_string(getpid()));
  ASSERT_TRUE(daemon.connected(10s));
  ASSERT_TRUE(daemon.subscribe(kPrefix + "/cmd/#"));
  const json ack = {{"alarm", "collision/catenary-3-4"}};

  auto r = post("/api/alarm/ack", ack);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401) << r->body;
  const auto [cookie, csrf] = login();
  ASSERT_FALSE(cookie.empty());
  r = post("/api/alarm/ack", ack, {{"Cookie", cookie}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
  EXPECT_NE(r->body.find("X-CSRF-Token"), std::string::npos);
  r = post("/api/alarm/ack", ack, {{"Cookie", cookie}, {"X-CSRF-Token", std::string(64, '0')}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
  r = post("/api/alarm/ack", ack, {{"Cookie", "catenary_web_session=" + std::string(64, 'a')}, {"X-CSRF-Token", csrf}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401) << r->body;
  // A request from another origin, even with the session and the token.
  r = post("/api/alarm/ack", ack, {{"Cookie", cookie}, {"X-CSRF-Token", csrf}, {"Origin", "http://evil.example"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
  EXPECT_TRUE(daemon.received().empty()) << "a refused command reached the broker";
  // Bad commands are refused before anything is sent.
  for (const json& bad : {json{{"alarm", "no-such-type/x"}}, json{{"alarm", 7}}, json::object(),
                          json{{"alarm", "collision/catenary-3-4"}, {"by", "someone else"}}}) {
    r = post("/api/alarm/ack", bad, {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << bad.dump() << " -> " << r->body;
  }
  r = post("/api/alarm/shelve", {{"alarm", "collision/catenary-3-4"}, {"duration_s", -5}},
           {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_TRUE(daemon.received().empty());

  // With both: published as catenaryd's native command, by the operator. No daemon answers
  // first: 504; then the test answers as catenaryd does, and the page hands the reply on.
  r = post("/api/alarm/ack", ack, {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 504) << r->body;
  const auto cmd = daemon.wait_for_topic(kPrefix + "/cmd/alarm/ack", 5s);
  ASSERT_TRUE(cmd);
  EXPECT_EQ(parse(cmd->payload), (json{{"alarm", "collision/catenary-3-4"}, {"by", "anna"}}));
  EXPECT_FALSE(cmd->retain);
  std::atomic<bool> stop{false};
  // Counted here, before the command is sent: counted in the thread, a command that arrived
  // before the thread first ran would be taken as already seen and never answered.
  const size_t seen_before = daemon.received().size();
  std::thread replier([&, seen_before] {
    size_t seen = seen_before;
    while (!stop) {
      const auto all = daemon.received();
      for (size_t i = seen; i < all.size(); ++i) {
        const json c = parse(all[i].payload);
        daemon.publish(kPrefix + "/event/command",
                       json{{"command", "alarm/shelve"}, {"t", 1.0}, {"ok", true}, {"alarm", c["alarm"]}, {"by", c["by"]}}
                           .dump());
      }
      seen = all.size();
      std::this_thread::sleep_for(20ms);
    }
  });
  r = post("/api/alarm/shelve", {{"alarm", "collision/catenary-3-4"}, {"duration_s", 900}},
           {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
  stop = true;
  replier.join();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  const json reply = parse(r->body);
  EXPECT_EQ(reply["reply"]["by"], "anna");
  EXPECT_EQ(reply["command"]["duration_s"], 900.0);

  // Logging out ends the session.
  r = post("/api/logout", json::object(), {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = post("/api/alarm/ack", ack, {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
}

TEST_F(WebHttp, PathsOutsideTheApiAndThePageFilesAre404) {
  start(false);
  if (!client_) return;  // skipped, or failed to start
  for (const char* path : {"/etc/passwd", "/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/web/app.js",
                           "/app.js/..", "/index.htm", "/chart.js/../../../../etc/passwd", "/chart.js/chart.js",
                           "/api", "/api/", "/api/nope", "/api/alarm", "/api/state/x", "/.git/config",
                           "/static/app.js"}) {
    auto r = client_->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path << " -> " << r->status << " " << r->body;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << path;
  }
  EXPECT_EQ(raw_status(web_port_, "GET /../../etc/passwd HTTP/1.1\r\nHost: x\r\n\r\n"), 404);
  auto r = client_->Get("/api/login");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  r = client_->Post("/api/state", "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  r = client_->Delete("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
}

TEST_F(WebHttp, OversizedAndMalformedRequestsGet4xxAndTheServiceGoesOn) {
  start(true);
  if (!client_) return;  // skipped, or failed to start
  auto body_status = [&](const std::string& body, const std::string& type = "application/json") {
    auto r = client_->Post("/api/login", body, type.c_str());
    return r ? r->status : 0;
  };
  EXPECT_EQ(body_status(std::string(20000, ' ') + "{}"), 413);
  EXPECT_EQ(body_status("{\"user\": \"anna\", \"password\": "), 400);
  EXPECT_EQ(body_status("[1, 2]"), 400);
  EXPECT_EQ(body_status("{\"user\": \"anna\", \"password\": \"x\", \"admin\": true}"), 400);
  EXPECT_EQ(body_status("{\"user\": 5, \"password\": \"x\"}"), 400);
  EXPECT_EQ(body_status("\xff\xfe{}"), 400);
  EXPECT_EQ(body_status("user=anna&password=x", "application/x-www-form-urlencoded"), 415);
  EXPECT_EQ(body_status(json({{"user", std::string(100, 'a')}, {"password", "x"}}).dump()), 400);
  // At the socket: a long URI, a huge header, a garbled request line, a lying length.
  EXPECT_EQ(raw_status(web_port_, "GET /" + std::string(10000, 'a') + " HTTP/1.1\r\nHost: x\r\n\r\n"), 414);
  const int big_header = raw_status(web_port_, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'b') + "\r\n\r\n");
  EXPECT_TRUE(big_header >= 400 && big_header < 500) << big_header;
  const int garbage = raw_status(web_port_, "\x16\x03\x01 garbage\r\n\r\n");
  EXPECT_TRUE(garbage == 0 || (garbage >= 400 && garbage < 500)) << garbage;
  // A lying length: the server reads (and drops) the declared body until its 5 s read timeout
  // ends, then answers 413, so the test waits well past 5 s for it. (No body bytes after the
  // headers: data still unread on the server's side would turn its close into a reset that
  // loses the answer.)
  const int lying = raw_status(web_port_,
                               "POST /api/login HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                               "Content-Length: 99999999\r\n\r\n",
                               /*wait_s=*/15);
  EXPECT_EQ(lying, 413);
  // A POST without a Content-Length, or chunked, is refused at once (headers only, as above).
  EXPECT_EQ(raw_status(web_port_, "POST /api/login HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\r\n"),
            411);
  EXPECT_EQ(raw_status(web_port_, "POST /api/login HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                                  "Transfer-Encoding: chunked\r\n\r\n"),
            411);
  // A length that is not one number.
  for (const char* length : {"Content-Length: 2x", "Content-Length: -1", "Content-Length: 2\r\nContent-Length: 2"})
    EXPECT_EQ(raw_status(web_port_, std::string("POST /api/login HTTP/1.1\r\nHost: x\r\n"
                                                 "Content-Type: application/json\r\n") +
                                         length + "\r\n\r\n"),
              400)
        << length;
  // Still there and answering.
  auto r = client_->Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

// A refused request's body is read and dropped, never taken for a request of its own: a form of
// another site can POST any text, a request line and headers included, past the checks. Each
// refused request here carries a request as its body, sent after its headers, and a GET that
// closes the connection follows: two answers, the refusal and the GET's, never one for the
// request in the body.
TEST_F(WebHttp, ARefusedRequestsBodyIsNeverTakenForARequest) {
  start(true);
  if (!client_) return;  // skipped, or failed to start
  const std::string smuggled = "GET /api/nope HTTP/1.1\r\nHost: x\r\n\r\n";
  const std::string last = "GET /api/state HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  const auto carrying = [&](const std::string& head) {
    return raw_exchange(web_port_, {{head + "Content-Length: " + std::to_string(smuggled.size()) + "\r\n\r\n", false},
                                    {smuggled, true},
                                    {last, true}});
  };
  using Statuses = std::vector<int>;
  EXPECT_EQ(carrying("POST /api/login HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n"), (Statuses{415, 200}));
  EXPECT_EQ(carrying("POST /api/alarm/ack HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                     "Origin: http://elsewhere.example\r\n"),
            (Statuses{403, 200}));
  EXPECT_EQ(carrying("POST /api/state HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"),
            (Statuses{405, 200}));
  EXPECT_EQ(carrying("DELETE /api/state HTTP/1.1\r\nHost: x\r\n"), (Statuses{405, 200}));
  EXPECT_EQ(carrying("PUT /index.html HTTP/1.1\r\nHost: x\r\n"), (Statuses{405, 200}));
  // Without a body the refusal comes at the headers, and the connection goes on the same.
  EXPECT_EQ(raw_exchange(web_port_, {{"DELETE /api/state HTTP/1.1\r\nHost: x\r\n\r\n", true}, {last, true}}),
            (Statuses{405, 200}));
}

}  // namespace
}  // namespace catenary::test
