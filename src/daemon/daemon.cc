#include "catenary/daemon/daemon.h"

#include <sys/stat.h>
#include <systemd/sd-daemon.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>
#include <thread>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "catenary/mqtt/password_file.h"

#ifndef CATENARY_VERSION
#define CATENARY_VERSION "unknown"
#endif

namespace catenary::daemon {

namespace {

namespace fs = std::filesystem;
using service::OutMessage;

// Main-loop timing (wall clock).
constexpr auto kPopTimeout = std::chrono::milliseconds(50);
constexpr double kTickPeriodS = 0.1;
constexpr double kStatusPeriodS = 5;
constexpr double kSummaryPeriodS = 30;   // at most one bad-input summary line per this
constexpr std::size_t kMaxMessagesPerIteration = 1000;
// A prediction busy for longer than this counts as a stuck pipeline: no watchdog pings. One
// prediction of the paper's hoist takes seconds; this is generous.
constexpr double kPredictorStuckS = 900;

// Set by the signal handlers; polled by Daemon::run().
std::atomic<bool> g_stop_signal{false};
std::atomic<bool> g_reload_signal{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int) { g_stop_signal.store(true); }
extern "C" void on_reload_signal(int) { g_reload_signal.store(true); }

double wall_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double epoch_s(std::chrono::system_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

bool under_systemd() { return std::getenv("JOURNAL_STREAM") || std::getenv("INVOCATION_ID"); }

// "<3>" etc.: the journal reads sd-daemon priority prefixes on stderr (SyslogLevelPrefix=).
class SdPriorityFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    const char* p = "<6>";
    switch (msg.level) {
      case spdlog::level::trace:
      case spdlog::level::debug: p = "<7>"; break;
      case spdlog::level::info: p = "<6>"; break;
      case spdlog::level::warn: p = "<4>"; break;
      case spdlog::level::err: p = "<3>"; break;
      case spdlog::level::critical: p = "<2>"; break;
      default: break;
    }
    dest.append(p, p + 3);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<SdPriorityFlag>(); }
};

void notify(const std::string& text) { sd_notify(0, text.c_str()); }

// The settings whose change needs a new client (a new connection).
bool same_broker(const mqtt::Options& a, const mqtt::Options& b) {
  auto subs = [](const mqtt::Options& o) {
    std::vector<std::pair<std::string, int>> v;
    for (const auto& s : o.subscriptions) v.emplace_back(s.filter, s.qos);
    return v;
  };
  const auto will = [](const mqtt::Options& o) {
    return o.will ? o.will->topic + "\n" + o.will->payload : std::string();
  };
  return a.host == b.host && a.port == b.port && a.client_id == b.client_id &&
         a.keepalive_s == b.keepalive_s && a.connect_timeout_s == b.connect_timeout_s &&
         a.username == b.username && a.password == b.password && a.tls.enabled == b.tls.enabled &&
         a.tls.ca_file == b.tls.ca_file && a.tls.ca_dir == b.tls.ca_dir &&
         a.tls.cert_file == b.tls.cert_file && a.tls.key_file == b.tls.key_file &&
         a.tls.insecure_skip_verify == b.tls.insecure_skip_verify &&
         a.session_expiry_s == b.session_expiry_s && will(a) == will(b) &&
         a.backoff.min_s == b.backoff.min_s && a.backoff.max_s == b.backoff.max_s &&
         a.max_payload_bytes == b.max_payload_bytes && subs(a) == subs(b);
}

// Fills the client options that the configuration file does not hold: the password, the
// status will, the subscriptions. False with `error` when the password cannot be read.
bool complete_broker_options(service::DaemonConfig& c, const service::Monitor& monitor,
                             std::string* error) {
  mqtt::Options& o = c.broker;
  if (!c.password_file.empty()) {
    auto p = mqtt::read_password_file(c.password_file, error);
    if (!p) return false;
    o.password = *p;
  } else if (!o.username.empty() && std::getenv("CREDENTIALS_DIRECTORY")) {
    std::string why;
    if (auto path = mqtt::credential_path("mqtt-password", &why); path && fs::exists(*path)) {
      auto p = mqtt::read_password_file(*path, error);
      if (!p) return false;
      o.password = *p;
    }
  }
  const std::string status = c.topic_prefix + "/status";
  o.will = mqtt::Will{status, std::string(R"({"state":"offline","version":")") + CATENARY_VERSION + "\"}", 1,
                      true, 0};
  o.subscriptions.clear();
  for (const auto& f : monitor.subscriptions()) o.subscriptions.push_back({f, 1});
  return true;
}

}  // namespace

std::shared_ptr<spdlog::logger> make_logger(const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("catenaryd", sink);
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  if (under_systemd()) {
    formatter->add_flag<SdPriorityFlag>('*').set_pattern("%*%v");
  } else {
    formatter->set_pattern("%Y-%m-%d %H:%M:%S.%e [%l] %v");
  }
  logger->set_formatter(std::move(formatter));
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);
  return logger;
}

void install_signal_handlers() {
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = on_stop_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sa.sa_handler = on_reload_signal;
  sigaction(SIGHUP, &sa, nullptr);
  sa.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &sa, nullptr);
}

std::unique_ptr<Daemon> Daemon::create(const std::string& config_file, std::string* error,
                                       int* exit_code) {
  std::unique_ptr<Daemon> d(new Daemon());
  if (!d->init(config_file, error, exit_code)) return nullptr;
  return d;
}

Daemon::~Daemon() {
  if (client_) client_->stop();
}

bool Daemon::init(const std::string& config_file, std::string* error, int* exit_code) {
  *exit_code = kExitUsage;
  auto config = service::load_daemon_config(config_file, error);
  if (!config) return false;
  config_ = std::make_unique<service::DaemonConfig>(std::move(*config));
  logger_ = make_logger(config_->log_level);
  *exit_code = kExitFailure;

  // The state directory: alarm states and the outbox.
  std::error_code ec;
  const fs::path dir(config_->state_dir);
  if (!fs::exists(dir, ec)) {
    if (!fs::create_directories(dir, ec)) {
      *error = config_->state_dir + ": cannot create the state directory: " + ec.message();
      return false;
    }
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace, ec);
    logger_->info("created the state directory {}", config_->state_dir);
  }
  store_ = std::make_unique<alarm::StateStore>(config_->state_dir);
  std::string why;
  outbox_ = alarm::Outbox::open(config_->state_dir, &why);
  if (!outbox_) {
    *error = "cannot open the alarm outbox: " + why;
    return false;
  }
  for (const auto& w : outbox_->warnings()) logger_->warn("outbox: {}", w);

  predictor_ = std::make_unique<service::BackgroundPredictor>();
  monitor_ = std::make_unique<service::Monitor>(*config_, *predictor_);

  const alarm::StateStore::LoadResult saved = store_->load();
  switch (saved.status) {
    case alarm::StateStore::LoadStatus::kLoaded: {
      for (const auto& note : monitor_->restore_alarms(saved.snapshot)) logger_->warn("alarm state: {}", note);
      logger_->info("restored {} alarm states from {}", saved.snapshot.alarms.size(), store_->file());
      break;
    }
    case alarm::StateStore::LoadStatus::kMissing:
      logger_->info("no saved alarm states in {}: starting with fresh states", store_->file());
      break;
    case alarm::StateStore::LoadStatus::kBad: {
      const std::string bad = store_->file() + ".bad";
      fs::rename(store_->file(), bad, ec);
      logger_->error("THE SAVED ALARM STATES ARE UNUSABLE: {}", saved.message);
      logger_->error("starting with fresh alarm states; the bad file is kept as {}{}", bad,
                     ec ? " (could not rename it: " + ec.message() + ")" : "");
      break;
    }
  }
  monitor_->reserve_event_ids_through(outbox_->max_id());
  if (outbox_->pending_count() > 0)
    logger_->info("{} alarm events from an earlier run are pending: published on connection",
                  outbox_->pending_count());

  if (!complete_broker_options(*config_, *monitor_, error)) return false;
  std::string valid;
  if (!config_->broker.validate(&valid)) {
    *error = config_->file + ": broker options: " + valid;
    *exit_code = kExitUsage;
    return false;
  }
  *exit_code = kExitOk;
  return true;
}

bool Daemon::make_client(std::string* error) {
  mqtt::Options o = config_->broker;
  o.online_payload = std::string(R"({"state":"online","version":")") + CATENARY_VERSION +
                     "\",\"since\":" + std::to_string(static_cast<long long>(std::floor(wall_s()))) + "}";
  mqtt::Handlers h;
  h.on_connected = [this](bool) { connected_event_ = true; };
  h.on_delivered = [this](int mid, bool ok, int reason) { on_delivered(mid, ok, reason); };
  client_ = std::make_unique<mqtt::MqttClient>(std::move(o), std::move(h), logger_);
  return client_->start(error);
}

void Daemon::on_delivered(int mid, bool ok, int reason) {
  std::lock_guard lock(delivery_mutex_);
  const auto it = in_flight_.find(mid);
  if (it == in_flight_.end()) return;  // not an event (or QoS 0)
  const std::uint64_t id = it->second;
  in_flight_.erase(it);
  if (!ok) {
    ++delivery_failures_;
    logger_->error("the broker refused alarm event {} (reason {}): it stays in the outbox and is "
                   "published again on the next connection", id, reason);
    return;
  }
  std::string why;
  if (!outbox_->mark_delivered(id, &why) && !why.empty()) {
    ++outbox_mark_failures_;
    logger_->error("outbox: cannot record the delivery of event {}: {}", id, why);
  }
}

void Daemon::publish_event(const std::string& topic, const std::string& payload, bool retain,
                           std::uint64_t event_id) {
  std::lock_guard lock(delivery_mutex_);
  const mqtt::PublishResult r = client_->publish(topic, payload, 1, retain);
  if (r.accepted()) {
    in_flight_[r.mid] = event_id;
    ++counters_.published;
  } else {
    ++counters_.publish_rejected;
    logger_->warn("alarm event {} not accepted by the client ({}): it stays in the outbox", event_id, r.error);
  }
}

// QoS: retained messages (alarm states, predictions) and other events (command replies)
// QoS 1; the periodic estimates QoS 0 (the next one supersedes a lost one, and nothing
// queues up in memory while the broker is away).
void Daemon::publish_plain(const OutMessage& m) {
  const bool is_event = m.topic.compare(0, config_->topic_prefix.size() + 7, config_->topic_prefix + "/event/") == 0;
  const int qos = (m.retain || is_event) ? 1 : 0;
  const mqtt::PublishResult r = client_->publish(m.topic, m.payload, qos, m.retain);
  if (r.accepted()) {
    ++counters_.published;
  } else {
    ++counters_.publish_rejected;
    logger_->debug("not published to {}: {}", m.topic, r.error);
  }
}

void Daemon::save_state() {
  std::string why;
  if (store_->save(monitor_->alarm_snapshot(), &why)) {
    ++counters_.state_saves;
  } else {
    ++counters_.state_save_failures;
    logger_->error("cannot save the alarm states: {}", why);
  }
}

// Order per docs/alarms.md: outbox add (durable), save the state, publish.
void Daemon::handle(std::vector<OutMessage>& out) {
  if (out.empty()) return;
  std::vector<bool> durable(out.size(), false);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].event_id) continue;
    std::string why;
    logger_->info("alarm event {}: {}", *out[i].event_id, out[i].payload);
    if (outbox_->add({*out[i].event_id, out[i].topic, out[i].payload, out[i].retain}, &why)) {
      ++counters_.outbox_added;
      durable[i] = true;
    } else {
      ++counters_.outbox_failures;
      logger_->error("outbox: cannot store alarm event {} ({}); publishing it anyway", *out[i].event_id, why);
    }
  }
  if (monitor_->take_alarms_changed()) save_state();
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (durable[i]) {
      publish_event(out[i].topic, out[i].payload, out[i].retain, *out[i].event_id);
    } else if (out[i].event_id) {
      const mqtt::PublishResult r = client_->publish(out[i].topic, out[i].payload, 1, out[i].retain);
      r.accepted() ? ++counters_.published : ++counters_.publish_rejected;
    } else {
      publish_plain(out[i]);
    }
  }
  out.clear();
}

// After every (re)connection: the retained state of every alarm, then the outbox's pending
// events in id order, except those the client still holds (queued or in flight: it sends
// them itself after the reconnect, publishing them again would only add duplicates).
void Daemon::republish_after_connect() {
  ++counters_.reconnect_republishes;
  for (const OutMessage& m : monitor_->alarm_states()) publish_plain(m);
  std::size_t again = 0;
  for (const alarm::OutboxMessage& m : outbox_->pending()) {
    {
      std::lock_guard lock(delivery_mutex_);
      bool held = false;
      for (const auto& [mid, id] : in_flight_) held = held || id == m.id;
      if (held) continue;
    }
    publish_event(m.topic, m.payload, m.retain, m.id);
    ++again;
  }
  logger_->info("connected to {}:{}: published {} alarm states and {} pending alarm events",
                config_->broker.host, config_->broker.port, monitor_->alarm_states().size(), again);
}

void Daemon::reload() {
  ++counters_.reloads;
  logger_->info("SIGHUP: reloading {}", config_->file);
  std::string error;
  auto fresh = service::load_daemon_config(config_->file, &error);
  auto refuse = [&](const std::string& why) {
    ++counters_.reloads_refused;
    logger_->error("reload refused, the running configuration stays in use:");
    std::istringstream lines(why);
    for (std::string line; std::getline(lines, line);) logger_->error("  {}", line);
  };
  if (!fresh) return refuse(error);
  auto next = std::make_unique<service::DaemonConfig>(std::move(*fresh));
  auto monitor = std::make_unique<service::Monitor>(*next, *predictor_);
  if (!complete_broker_options(*next, *monitor, &error)) return refuse(error);
  if (std::string v; !next->broker.validate(&v)) return refuse("broker options: " + v);
  if (next->state_dir != config_->state_dir)
    logger_->warn("state_dir changed to {}: takes effect at the next start (still {})", next->state_dir,
                  config_->state_dir);
  for (const auto& note : monitor->restore_alarms(monitor_->alarm_snapshot()))
    logger_->warn("alarm state: {}", note);
  monitor->reserve_event_ids_through(outbox_->max_id());
  const bool reconnect = !same_broker(next->broker, config_->broker) || next->topic_prefix != config_->topic_prefix;
  next->state_dir = config_->state_dir;

  // The old monitor refers to the old configuration: drop it first.
  if (reconnect) {
    client_->stop();
    std::lock_guard lock(delivery_mutex_);
    in_flight_.clear();  // those events stay pending in the outbox: republished on connect
  }
  monitor_ = std::move(monitor);
  config_ = std::move(next);
  logger_->set_level(spdlog::level::from_str(config_->log_level));
  if (reconnect) {
    logger_->info("broker settings changed: reconnecting to {}:{}", config_->broker.host, config_->broker.port);
    client_.reset();
    std::string why;
    if (!make_client(&why)) logger_->error("the new MQTT client did not start: {}", why);
  } else {
    std::vector<OutMessage> states = monitor_->alarm_states();
    for (const auto& m : states) publish_plain(m);
  }
  save_state();
  logger_->info("configuration reloaded from {}", config_->file);
}

std::string Daemon::status_line() const {
  const mqtt::Stats s = client_->stats();
  const service::MonitorCounters& m = monitor_->counters();
  const ingest::IngestCounters in = monitor_->ingest_counters();
  std::uint64_t rejected = 0;
  for (auto r : in.rejected) rejected += r;
  std::size_t active = 0;
  for (const auto& a : monitor_->alarm_snapshot().alarms) active += a.state.active ? 1 : 0;
  std::ostringstream o;
  o << (client_->connected() ? "connected to " : "not connected to ") << config_->broker.host << ":"
    << config_->broker.port << "; messages " << in.messages << " (" << rejected << " bad); alarms active "
    << active << "; events " << m.alarm_transitions << ", pending " << outbox_->pending_count()
    << "; predictions " << m.predictions_applied << "; connects " << s.connects;
  if (const auto refused = delivery_failures_.load()) o << "; events refused by the broker " << refused;
  if (const auto failed = outbox_mark_failures_.load() + counters_.outbox_failures + counters_.state_save_failures)
    o << "; STATE DIRECTORY WRITE FAILURES " << failed;
  return o.str();
}

void Daemon::periodic(double now_s) {
  if (now_s - last_status_s_ >= kStatusPeriodS) {
    last_status_s_ = now_s;
    notify("STATUS=" + status_line());
  }

  // Bad input: the first at once, then one summary line at most every kSummaryPeriodS,
  // with the reasons and their counts.
  if (now_s - last_summary_s_ >= kSummaryPeriodS) {
    const ingest::IngestCounters in = monitor_->ingest_counters();
    std::string reasons;
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < ingest::kRejectionCount; ++r) {
      const std::uint64_t d = in.rejected[r] - last_rejected_[r];
      if (d == 0) continue;
      total += d;
      reasons += (reasons.empty() ? "" : ", ") + std::string(ingest::rejection_name(static_cast<ingest::Rejection>(r))) +
                 " " + std::to_string(d);
    }
    last_rejected_ = in.rejected;
    const mqtt::Stats s = client_->stats();
    const std::uint64_t dropped = s.dropped_oversize + s.dropped_inbox_full;
    if (dropped != last_dropped_) {
      reasons += (reasons.empty() ? "" : ", ") + std::string("dropped by the client (oversize or inbox full) ") +
                 std::to_string(dropped - last_dropped_);
      total += dropped - last_dropped_;
      last_dropped_ = dropped;
    }
    if (total > 0) {
      logger_->warn("{} bad input messages (since {:.0f} s ago at most): {}; next summary in {:.0f} s at the earliest",
                    total, std::min(now_s - last_summary_s_, now_s - started_s_), reasons, kSummaryPeriodS);
      last_summary_s_ = now_s;
    }
  }

  // Watchdog: only when the network thread and the pipeline both moved since the last ping.
  if (watchdog_usec_ > 0 && now_s - last_watchdog_s_ >= double(watchdog_usec_) / 2e6) {
    const std::uint64_t net = client_->progress();
    const std::uint64_t completed = predictor_->completed();
    if (completed != last_predictions_completed_ || !predictor_->busy()) {
      last_predictions_completed_ = completed;
      predictor_busy_since_s_ = predictor_->busy() ? now_s : -1;
    } else if (predictor_busy_since_s_ < 0) {
      predictor_busy_since_s_ = now_s;
    }
    const bool predictor_ok = predictor_busy_since_s_ < 0 || now_s - predictor_busy_since_s_ < kPredictorStuckS;
    const bool loop_ok = counters_.loop_iterations != last_ping_loop_;
    const bool net_ok = net != last_ping_net_progress_;
    if (net_ok && loop_ok && predictor_ok) {
      sd_notify(0, "WATCHDOG=1");
      last_watchdog_s_ = now_s;
      last_ping_net_progress_ = net;
      last_ping_loop_ = counters_.loop_iterations;
    } else {
      logger_->warn("watchdog not pinged: network thread {}, main loop {}, predictor {}",
                    net_ok ? "moving" : "STUCK", loop_ok ? "moving" : "STUCK", predictor_ok ? "ok" : "STUCK");
      last_watchdog_s_ = now_s;  // check again after another half period
    }
  }
}

int Daemon::run() {
  std::string error;
  if (!make_client(&error)) {
    logger_->error("the MQTT client did not start: {}", error);
    return kExitFailure;
  }
  started_s_ = wall_s();
  if (sd_watchdog_enabled(0, &watchdog_usec_) <= 0) watchdog_usec_ = 0;
  last_watchdog_s_ = last_status_s_ = started_s_;
  last_summary_s_ = started_s_ - kSummaryPeriodS;
  last_ping_net_progress_ = client_->progress();
  logger_->info("catenaryd {} running: {} ({} alarms), broker {}:{}, state in {}{}", CATENARY_VERSION,
                config_->topic_prefix, config_->rules.size(), config_->broker.host, config_->broker.port,
                config_->state_dir,
                watchdog_usec_ ? ", watchdog " + std::to_string(watchdog_usec_ / 1000) + " ms" : "");
  notify("READY=1\nSTATUS=" + status_line());

  std::vector<OutMessage> out;
  while (!stop_requested_ && !g_stop_signal) {
    ++counters_.loop_iterations;
    if (reload_requested_.exchange(false) | g_reload_signal.exchange(false)) reload();
    if (connected_event_.exchange(false)) republish_after_connect();

    auto msg = client_->pop_message(kPopTimeout);
    std::size_t handled = 0;
    for (; msg && handled < kMaxMessagesPerIteration; ++handled) {
      // Event clock: evaluate in event time before each message, as --replay does. The 100 ms
      // wall tick alone evaluates every speed x 0.1 s of event time when a log is fed at that
      // speed: beyond x10 longer than publish_interval_s, too few snapshots for the end-stop
      // window, results that depend on the replay speed.
      if (config_->event_clock) {
        const double received = epoch_s(msg->received);
        monitor_->tick(received, out);
        // A model run takes its wall time whatever the speed: wait for it, so that its result
        // comes at the event time it has in --replay (inline), not speed x run time later
        // (x20 with a 0.6 s run: 12 s of log). Messages wait in the client's inbox meanwhile.
        while (predictor_->busy() && !g_stop_signal) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        monitor_->poll_predictions(received, out);
      }
      monitor_->on_message(msg->topic, msg->payload, epoch_s(msg->received), out);
      handle(out);
      msg = handled + 1 < kMaxMessagesPerIteration ? client_->pop_message(std::chrono::milliseconds(0)) : std::nullopt;
    }
    const double now = wall_s();
    // Event clock with messages still waiting: the wall tick would see every stream as old as
    // the backlog (the clock is now + the lead of the newest sample handled) and call it stale.
    const bool backlog = config_->event_clock && handled >= kMaxMessagesPerIteration;
    if (now - last_tick_s_ >= kTickPeriodS && !backlog) {
      last_tick_s_ = now;
      monitor_->tick(now, out);
    } else {
      monitor_->poll_predictions(now, out);
    }
    handle(out);
    periodic(now);
  }

  logger_->info("stopping");
  notify("STOPPING=1\nSTATUS=stopping");
  save_state();
  client_->stop();
  {
    std::lock_guard lock(delivery_mutex_);
    if (!in_flight_.empty())
      logger_->warn("{} alarm events were not acknowledged before the stop: they stay in the outbox", in_flight_.size());
  }
  logger_->info("stopped; {} alarm events pending in the outbox", outbox_->pending_count());
  return kExitOk;
}

}  // namespace catenary::daemon
