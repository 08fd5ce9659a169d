#include "catenary/daemon/daemon.h"

#include <systemd/sd-daemon.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include "catenary/daemon/broker_options.h"
#include "catenary/daemon/history_options.h"
#include "catenary/daemon/wall_clock.h"
#include "catenary/history/history_output.h"
#include "catenary/daemon/journal_log.h"
#include "catenary/daemon/signals.h"
#include "catenary/alarm/installation.h"
#include "catenary/alarm/time_shift.h"

#ifndef CATENARY_VERSION
#define CATENARY_VERSION "unknown"
#endif

namespace catenary::daemon {

namespace {

namespace fs = std::filesystem;
using wire::OutMessage;

// Main-loop timing (service time: monotonic).
constexpr auto kPopTimeout = std::chrono::milliseconds(50);
constexpr double kTickPeriodS = 0.1;
constexpr double kStatusPeriodS = 5;
constexpr std::size_t kMaxMessagesPerIteration = 1000;
// daemon/storage: retries and the alarm's check (a failure raises it within this).
constexpr double kStorageCheckPeriodS = 1;
// A prediction busy for longer than this counts as a stuck pipeline: no watchdog pings. One
// prediction of the paper's hoist takes seconds; this is generous. SCADA hears of a hung run
// long before, from daemon/predictor (two prediction intervals, the Monitor's).
constexpr double kPredictorStuckS = 900;


void notify(const std::string& text) { sd_notify(0, text.c_str()); }

}  // namespace

std::unique_ptr<Daemon> Daemon::create(const std::string& config_file, std::string* error,
                                       int* exit_code, ClockSource clock) {
  std::unique_ptr<Daemon> d(new Daemon());
  d->clock_source_ = clock ? std::move(clock) : ClockSource(read_system_clocks);
  d->clock_.emplace(d->clock_source_());
  if (!d->init(config_file, error, exit_code)) return nullptr;
  return d;
}

Daemon::~Daemon() {
  if (sparkplug_) sparkplug_->stop();
  if (client_) client_->stop();
}

bool Daemon::init(const std::string& config_file, std::string* error, int* exit_code) {
  *exit_code = kExitUsage;
  auto config = config::load_daemon_config(config_file, error);
  if (!config) return false;
  config_ = std::make_unique<config::DaemonConfig>(std::move(*config));
  logger_ = make_logger(config_->log_level);
  *exit_code = kExitFailure;

  // The state directory: alarm states and the outbox. A directory or a disk that fails
  // (ENOSPC, EIO, a read-only mount) does not stop the service: it runs with its outbox in
  // memory and raises daemon/storage (docs/daemon.md, "When the disk fails").
  std::error_code ec;
  const fs::path dir(config_->state_dir);
  if (!fs::exists(dir, ec)) {
    if (fs::create_directories(dir, ec)) {
      fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace, ec);
      logger_->info("created the state directory {}", config_->state_dir);
    } else {
      logger_->error("{}: cannot create the state directory: {}; running without durable state", config_->state_dir,
                     ec.message());
    }
  }
  store_ = std::make_unique<alarm::StateStore>(config_->state_dir);
  outbox_ = alarm::Outbox::open(config_->state_dir);
  for (const auto& w : outbox_->warnings()) logger_->warn("outbox: {}", w);
  if (const auto p = outbox_->problem())
    logger_->error("outbox: {}: alarm events are kept in memory until the journal can be written", *p);
  // Before anything is published: the (installation id, run) every event carries.
  auto installation = alarm::start_installation(config_->state_dir, error);
  if (!installation) return false;
  for (const auto& w : installation->warnings) logger_->error("installation id: {}", w);
  origin_ = {installation->id, installation->run};
  logger_->info("installation {} run {}{}", origin_.installation_id, origin_.run,
                !installation->persisted ? " (for this run only: see above)"
                : installation->created  ? " (a new installation id)"
                                         : "");

  predictor_ = std::make_unique<service::BackgroundPredictor>();
  monitor_ = std::make_unique<service::Monitor>(config_->monitor, *predictor_);

  const std::optional<alarm::EngineSnapshot> saved = restore_states();
  monitor_->reserve_event_ids_through(outbox_->max_id());
  // Saved alarms this configuration has no rule for (a state file of a larger hoist) end as
  // a reload ends the alarms it drops; published once the client runs.
  if (saved) {
    monitor_->remove_saved_alarms(*saved, service_now_s(), start_out_);
    if (!start_out_.empty())
      logger_->warn("the saved alarms without a rule here are removed (removed events, retained states cleared)");
  }

  // The trip history (docs/history.md), when configured: <state dir>/history.sqlite.
  if (config_->history.enabled) {
    const std::string bad = history_options(*config_).check();
    if (!bad.empty()) {
      *error = "cannot open the trip history: " + bad;
      *exit_code = kExitUsage;
      return false;
    }
    open_history(service_now_s());  // a disk that fails: retried (storage.cc)
  }
  if (outbox_->pending_count() > 0)
    logger_->info("{} alarm events from an earlier run are pending: published on connection",
                  outbox_->pending_count());

  // Channels read from Sparkplug gateways: their births, data and deaths on this connection.
  gateway_ = make_gateway_input(*config_);
  const std::vector<std::string> subscriptions = input_subscriptions(*monitor_, gateway_.get());
  if (gateway_) logger_->info("{} channels read from Sparkplug gateways", config_->sparkplug.channels.size());
  client_options_ = client_options(config_->broker);
  if (!complete_client_options(client_options_, config_->broker, monitor_->topics().full(wire::kStatusPath),
                               subscriptions, wall_of(service_now_s()), error, monitor_->topics().command_filter()))
    return false;
  json::Problems problems;
  if (!check_client_options(client_options_, problems)) {
    *error = problems.text(config_->file);
    *exit_code = kExitUsage;
    return false;
  }
  if (config_->sparkplug.publishes_sparkplug()) {
    // The edge node: a connection of its own to the same broker (docs/sparkplug.md).
    const auto& m = config_->monitor;
    SparkplugOutputSettings s{config_->sparkplug,
                              sparkplug::catalogue_spec(m.hoist.rope_count(), m.estimation.harmonics.harmonic_count,
                                                        true, m.rules, m.estimation.resonance_min_excitation_mm),
                              client_options_, config_->state_dir};
    auto output = std::make_unique<SparkplugOutput>(std::move(s), logger_);
    sparkplug_ = output.get();
    outputs_.push_back(std::move(output));
  }
  *exit_code = kExitOk;
  return true;
}

bool Daemon::make_client(std::string* error) {
  mqtt::Options o = client_options_;
  o.online_payload = wire::with_origin(online_status_payload(wall_of(service_now_s())), origin_);
  mqtt::Handlers h;
  h.on_connected = [this](bool) { connected_event_ = true; };
  h.on_disconnected = [this](int) { disconnected_event_ = true; };
  h.on_subscribed = [this](const mqtt::SubscribeResult& r) {
    std::lock_guard lock(suback_mutex_);
    subacks_.push_back(r);
  };
  h.on_delivered = [this](int mid, bool ok, int reason) { on_delivered(mid, ok, reason); };
  client_ = std::make_unique<mqtt::MqttClient>(std::move(o), std::move(h), logger_);
  return client_->start(error);
}

// The broker's answer to the command subscription: refused, operators' commands cannot reach
// the service, which SCADA must see (daemon/commands) rather than silence.
void Daemon::take_subacks(std::vector<OutMessage>& out) {
  std::vector<mqtt::SubscribeResult> taken;
  {
    std::lock_guard lock(suback_mutex_);
    taken.swap(subacks_);
  }
  const std::string filter = monitor_->topics().command_filter();
  for (const mqtt::SubscribeResult& r : taken) {
    if (r.filter != filter) continue;
    const std::string detail =
        r.granted() ? "the broker granted the command subscription " + filter
                    : fmt::format("the broker refused the subscription to {} (SUBACK reason code 0x{:02X}{}): operators' "
                                  "acks and shelves cannot reach the service; grant it read access to that filter",
                                  filter, r.reason_code, r.reason_code == 0x87 ? ", not authorized" : "");
    if (!r.granted()) logger_->error("{}", detail);
    monitor_->report_daemon_condition("commands", !r.granted(), detail, service_now_s(), out);
  }
  handle(out, service_now_s());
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
  // A delivery the journal cannot record leaves the outbox not durable: daemon/storage.
  const bool was_durable = outbox_->durable();
  outbox_->mark_delivered(id);
  if (was_durable && !outbox_->durable()) ++outbox_mark_failures_;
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

// QoS and retain follow from the message's kind (wire/message.h).
void Daemon::publish_plain(const OutMessage& m) {
  const std::string topic = monitor_->topics().full(m.path);
  const mqtt::PublishResult r = client_->publish(topic, m.payload, m.qos(), m.retain());
  if (r.accepted()) {
    ++counters_.published;
  } else {
    ++counters_.publish_rejected;
    logger_->debug("not published to {}: {}", topic, r.error);
  }
}

// A failure is retried by check_storage (and at the next change) and raises daemon/storage.
void Daemon::save_state() {
  std::string why;
  if (store_->save(monitor_->alarm_snapshot(), &why)) {
    ++counters_.state_saves;
    if (state_save_problem_) logger_->info("the alarm states are saved again in {}", store_->file());
    state_save_problem_.reset();
  } else {
    ++counters_.state_save_failures;
    if (state_save_problem_ != why) logger_->error("cannot save the alarm states: {}", why);
    state_save_problem_ = why;
  }
}

// The native topics first, then each output, which may answer with messages of its own:
// those are published natively and given to the outputs once more (an answer to an answer is
// dropped and logged: outputs must not feed each other in a loop).
void Daemon::handle(std::vector<OutMessage>& out, double now_s) {
  if (out.empty()) return;
  // A tick's messages (a score of estimates) wake the network thread once, not once each.
  const mqtt::MqttClient::WakeupBatch batch(*client_);
  for (OutMessage& m : out) wire::stamp_origin(m, origin_);
  publish_natively(out);
  std::vector<OutMessage> more;
  const double wall = wall_of(now_s);  // the outputs show and stamp wall time
  for (const auto& o : outputs_) o->consume(out, wall, more);
  out.clear();
  if (more.empty()) return;
  // The pipeline reads some answers back (the forecast's warnings): published with them.
  std::vector<OutMessage> alarms;
  monitor_->read_back(more, now_s, alarms);
  for (OutMessage& m : alarms) more.push_back(std::move(m));
  for (OutMessage& m : more) wire::stamp_origin(m, origin_);
  publish_natively(more);
  std::vector<OutMessage> again;
  for (const auto& o : outputs_) o->consume(more, wall, again);
  if (!again.empty()) logger_->error("{} messages answered to answers of outputs: dropped", again.size());
}

// A command an output serves itself (cmd/history/baseline): true when one took it.
bool Daemon::output_command(std::string_view topic, std::string_view payload, double now_s, std::vector<OutMessage>& out) {
  const auto name = monitor_->topics().command_name(topic);
  if (!name) return false;
  for (const auto& o : outputs_)
    if (o->command(*name, payload, wall_of(now_s), out)) return true;
  return false;
}

// Commands from the outputs go through the pipeline's own command path (cmd/<name>).
void Daemon::take_output_commands(double now_s, std::vector<OutMessage>& out) {
  for (const auto& o : outputs_)
    for (const service::InboundCommand& c : o->take_commands())
      monitor_->on_message(monitor_->topics().full(std::string(wire::kCommandPath) + c.name), c.payload, now_s, out);
}

// Order per docs/alarms.md: outbox add (durable), save the state, publish.
void Daemon::publish_natively(const std::vector<OutMessage>& out) {
  if (!config_->sparkplug.publishes_native()) {
    // Sparkplug only: no native topics and no outbox (the edge node keeps its own forward
    // store), but the alarm states are saved as always.
    if (monitor_->take_alarms_changed()) save_state();
    return;
  }
  std::vector<bool> tracked(out.size(), false);  // through the outbox
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].durable()) continue;
    std::string why;
    logger_->info("alarm event {}: {}", *out[i].event_id, out[i].payload);
    // Durable or kept in memory (the disk failed: daemon/storage), the event is tracked until
    // the broker acknowledges it. Refused (an id already pending: a defect) it is published as
    // a plain message.
    switch (outbox_->add({*out[i].event_id, monitor_->topics().full(out[i].path), out[i].payload, out[i].retain()},
                         &why)) {
      case alarm::Added::kDurable:
        ++counters_.outbox_added;
        tracked[i] = true;
        break;
      case alarm::Added::kInMemory:
        ++counters_.outbox_failures;
        tracked[i] = true;
        logger_->warn("outbox: alarm event {} kept in memory only ({})", *out[i].event_id, why);
        break;
      case alarm::Added::kRefused:
        ++counters_.outbox_failures;
        logger_->error("outbox: alarm event {} refused ({}); publishing it untracked", *out[i].event_id, why);
        break;
    }
  }
  if (monitor_->take_alarms_changed()) save_state();
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (tracked[i]) {
      publish_event(monitor_->topics().full(out[i].path), out[i].payload, out[i].retain(), *out[i].event_id);
    } else {
      publish_plain(out[i]);
    }
  }
}

// After every (re)connection: the retained state of every alarm, then the outbox's pending
// events in id order, except those the client still holds (queued or in flight: it sends
// them itself after the reconnect, publishing them again would only add duplicates).
void Daemon::republish_after_connect() {
  ++counters_.reconnect_republishes;
  if (!config_->sparkplug.publishes_native()) return;
  std::vector<OutMessage> states = monitor_->alarm_states();
  for (OutMessage& m : states) {
    wire::stamp_origin(m, origin_);
    publish_plain(m);
  }
  const std::size_t again = republish_pending();
  logger_->info("connected to {}:{}: published {} alarm states and {} pending alarm events",
                client_options_.host, client_options_.port, states.size(), again);
}

std::size_t Daemon::republish_pending() {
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
  return again;
}

double Daemon::service_now_s() {
  if (const auto step = clock_->observe(clock_source_())) {
    ++counters_.clock_steps;
    logger_->warn("the wall clock stepped {} by {:.3f} s: published and saved times follow it; delays, shelves "
                  "and timers keep their elapsed time",
                  step->forward() ? "forward" : "backward", std::abs(step->size_s));
    if (monitor_) monitor_->set_wall_offset_s(clock_->wall_offset_s());
    clock_stepped_ = true;
  }
  return clock_->now_s();
}

void Daemon::periodic(double now_s) {
  if (timers_.take(storage_timer_, now_s)) {
    std::vector<OutMessage> out;
    check_storage(now_s, out);
    handle(out, now_s);
  }
  if (timers_.take(status_timer_, now_s)) notify("STATUS=" + status_line());
  log_bad_input(now_s);
  // Watchdog: only when the network thread and the pipeline both moved since the last ping.
  if (watchdog_ && timers_.take(watchdog_timer_, now_s)) {
    const WatchdogVerdict v = watchdog_->check(
        {client_->progress(), counters_.loop_iterations, predictor_->completed(), predictor_->busy()}, now_s);
    if (v.ping) {
      sd_notify(0, "WATCHDOG=1");
    } else {
      logger_->warn("watchdog not pinged: network thread {}, main loop {}, predictor {}",
                    v.network_ok ? "moving" : "STUCK", v.loop_ok ? "moving" : "STUCK",
                    v.predictor_ok ? "ok" : "STUCK");
    }
  }
}

int Daemon::run() {
  std::string error;
  if (!make_client(&error)) {
    logger_->error("the MQTT client did not start: {}", error);
    return kExitFailure;
  }
  started_s_ = service_now_s();
  if (sparkplug_) {
    if (!sparkplug_->start(&error)) {
      logger_->error("the Sparkplug MQTT client did not start: {}", error);
      return kExitFailure;
    }
    // The restored alarm states are the edge node's first values (its DBIRTH carries them).
    std::vector<OutMessage> more;
    sparkplug_->consume(monitor_->alarm_states(), wall_of(started_s_), more);
  }
  handle(start_out_, started_s_);
  if (sd_watchdog_enabled(0, &watchdog_usec_) <= 0) watchdog_usec_ = 0;
  tick_timer_ = timers_.add(kTickPeriodS, 0);
  status_timer_ = timers_.add(kStatusPeriodS, started_s_ + kStatusPeriodS);
  storage_timer_ = timers_.add(kStorageCheckPeriodS, started_s_);  // at once: a disk that failed at start
  if (watchdog_usec_ > 0) {
    const double half_s = double(watchdog_usec_) / 2e6;
    watchdog_timer_ = timers_.add(half_s, started_s_ + half_s);
    watchdog_ = std::make_unique<WatchdogGuard>(kPredictorStuckS, client_->progress());
  }
  last_summary_s_ = started_s_ - 1e9;
  logger_->info("catenaryd {} running: {} ({} alarms), broker {}:{}, state in {}{}", CATENARY_VERSION,
                config_->monitor.topic_prefix, config_->monitor.rules.size(), client_options_.host,
                client_options_.port, config_->state_dir,
                watchdog_usec_ ? ", watchdog " + std::to_string(watchdog_usec_ / 1000) + " ms" : "");
  notify("READY=1\nSTATUS=" + status_line());

  std::vector<OutMessage> out;
  const bool event_clock = config_->monitor.event_clock;
  while (!stop_requested_ && !take_stop_signal()) {
    ++counters_.loop_iterations;
    if (reload_requested_.exchange(false) | take_reload_signal()) reload();
    if (disconnected_event_.exchange(false) && gateway_) {
      const double now = service_now_s();
      apply_gateway(gateway_->on_connection_lost(now), now);
    }
    if (connected_event_.exchange(false)) republish_after_connect();
    take_subacks(out);

    // Wall clock: the inbox is read once per tick (the tick evaluates what came, and each
    // message keeps its receive time), not on a wakeup per message; an operator's command ends
    // the wait at once. Event clock: each message as it comes (see below).
    std::optional<mqtt::Message> msg;
    if (event_clock) {
      msg = client_->pop_message(kPopTimeout);
    } else {
      const double wait_s = std::clamp(timers_.due_s(tick_timer_) - service_now_s(), 0.0, kTickPeriodS);
      client_->wait_batch(std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(wait_s)));
      msg = client_->pop_message(std::chrono::milliseconds(0));
    }
    std::size_t handled = 0;
    for (; msg && handled < kMaxMessagesPerIteration; ++handled) {
      // Event clock: evaluate in event time before each message, as --replay does. The 100 ms
      // wall tick alone evaluates every speed x 0.1 s of event time when a log is fed at that
      // speed: beyond x10 longer than publish_interval_s, too few snapshots for the end-stop
      // window, results that depend on the replay speed.
      if (event_clock) {
        const double received = clock_->service_s(mono_s(msg->received_mono));
        monitor_->tick(received, out);
        // A model run takes its wall time whatever the speed: wait for it, so that its result
        // comes at the event time it has in --replay (inline), not speed x run time later
        // (x20 with a 0.6 s run: 12 s of log). Messages wait in the client's inbox meanwhile.
        while (predictor_->busy() && !stop_signalled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        monitor_->poll_predictions(received, out);
      }
      // Its receive time on service time (monotonic: a step since does not move it).
      const double received_s = clock_->service_s(mono_s(msg->received_mono));
      // A retained message is never a command an output serves: the Monitor refuses it.
      if (gateway_message(msg->topic, msg->payload, received_s)) {
        // a gateway's birth, data or death: taken by the gateway input
      } else if (msg->retain || !output_command(msg->topic, msg->payload, received_s, out))
        monitor_->on_message(msg->topic, msg->payload, received_s, out, msg->retain);
      handle(out, received_s);
      msg = handled + 1 < kMaxMessagesPerIteration ? client_->pop_message(std::chrono::milliseconds(0)) : std::nullopt;
    }
    const double now = service_now_s();
    const mqtt::Stats client_stats = client_->stats();
    monitor_->set_client_drops({client_stats.dropped_oversize, client_stats.dropped_inbox_full});
    // Event clock with messages still waiting: the wall tick would see every stream as old as
    // the backlog (the clock is now + the lead of the newest sample handled) and call it stale.
    const bool backlog = event_clock && handled >= kMaxMessagesPerIteration;
    take_output_commands(now, out);
    if (!backlog && timers_.take(tick_timer_, now)) {
      if (gateway_) apply_gateway(gateway_->tick(now), now);
      monitor_->tick(now, out);
      for (const auto& o : outputs_) o->tick(wall_of(now), out);
    } else {
      monitor_->poll_predictions(now, out);
    }
    // After a step of the wall clock: the retained states and alarms.json with the times as
    // now shown (handle saves them: the monitor counts the new offset as a change).
    if (std::exchange(clock_stepped_, false))
      for (OutMessage& m : monitor_->alarm_states()) out.push_back(std::move(m));
    handle(out, now);
    periodic(now);
  }

  logger_->info("stopping");
  notify("STOPPING=1\nSTATUS=stopping");
  save_state();
  if (sparkplug_) sparkplug_->stop();  // its NDEATH first (docs/sparkplug.md)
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
