// The state directory when the disk fails (docs/daemon.md, "When the disk fails"): the saved
// alarm states read at start, the trip history opened and reopened, and daemon/storage, the
// alarm that tells SCADA the service is running without durable state. Nothing here stops
// the service: the alarms keep being evaluated and published, undelivered events wait in
// the outbox's memory, and every part is retried until the disk takes it again.
#include <chrono>
#include <filesystem>
#include <thread>

#include <spdlog/spdlog.h>

#include "catenary/alarm/time_shift.h"
#include "catenary/daemon/daemon.h"
#include "catenary/daemon/history_options.h"

namespace catenary::daemon {

namespace {

namespace fs = std::filesystem;

// A read error may be transient (a flaky cable, a disk that recovers): read again a few
// times, kStateReadPauseS apart, before starting without the saved states.
constexpr int kStateReadAttempts = 3;
constexpr double kStateReadPauseS = 0.3;
// A history that cannot be opened is tried again this often (an open costs a schema check:
// milliseconds).
constexpr double kHistoryRetryS = 5;

}  // namespace

std::optional<alarm::EngineSnapshot> Daemon::restore_states() {
  alarm::StateStore::LoadResult saved = store_->load();
  for (int attempt = 1; attempt < kStateReadAttempts && saved.status == alarm::StateStore::LoadStatus::kUnreadable;
       ++attempt) {
    logger_->warn("cannot read the saved alarm states ({}): trying again", saved.message);
    std::this_thread::sleep_for(std::chrono::duration<double>(kStateReadPauseS));
    saved = store_->load();
  }
  std::error_code ec;
  switch (saved.status) {
    case alarm::StateStore::LoadStatus::kLoaded: {
      // Saved later than now: the clock stepped back while the service was down. Taken as if
      // the states were saved now, so that no alarm waits for its saved time to come again
      // (delays and shelves resume with what was left of them).
      alarm::EngineSnapshot snapshot = saved.snapshot;
      const double now = wall_of(service_now_s());
      if (const auto latest = alarm::latest_time_s(snapshot); latest && *latest - now > kClockStepThresholdS) {
        logger_->warn("the saved alarm states are {:.3f} s ahead of the clock (it stepped back while the service "
                      "was down): their times are moved back by that much", *latest - now);
        snapshot = alarm::shifted(std::move(snapshot), now - *latest);
      }
      for (const auto& note : monitor_->restore_alarms(snapshot)) logger_->warn("alarm state: {}", note);
      logger_->info("restored {} alarm states from {}", saved.snapshot.alarms.size(), store_->file());
      return snapshot;
    }
    case alarm::StateStore::LoadStatus::kMissing:
      logger_->info("no saved alarm states in {}: starting with fresh states", store_->file());
      break;
    case alarm::StateStore::LoadStatus::kUnreadable: {
      // Not corruption: the file is moved, not marked bad (StateStore::set_aside_unreadable).
      std::string why;
      const auto aside = store_->set_aside_unreadable(&why);
      state_load_problem_ = "the saved alarm states could not be read (" + saved.message +
                            "): started with fresh states; the file is " +
                            (aside ? "kept as " + *aside : "left in place (" + why + ")");
      logger_->error("{}", *state_load_problem_);
      break;
    }
    case alarm::StateStore::LoadStatus::kBad: {
      const std::string bad = store_->file() + ".bad";
      fs::rename(store_->file(), bad, ec);
      logger_->error("THE SAVED ALARM STATES ARE UNUSABLE: {}", saved.message);
      logger_->error("starting with fresh alarm states; the bad file is kept as {}{}", bad,
                     ec ? " (could not rename it: " + ec.message() + ")" : "");
      break;
    }
  }
  return std::nullopt;
}

void Daemon::open_history(double now_s) {
  std::string why;
  auto history = history::HistoryOutput::open(history_options(*config_), &why);
  if (!history) {
    if (history_problem_ != why) logger_->error("cannot open the trip history: {}; trying again every {} s", why, kHistoryRetryS);
    history_problem_ = why;
    history_retry_s_ = now_s + kHistoryRetryS;
    return;
  }
  if (history_problem_) logger_->info("the trip history is open again");
  history_problem_.reset();
  logger_->info("trip history in {}", config_->history.path);
  history_ = history.get();
  history_counters_ = history_->history().counters();
  outputs_.push_back(std::move(history));
}

std::vector<std::string> Daemon::storage_problems() const {
  std::vector<std::string> out;
  if (const auto p = outbox_->problem()) out.push_back("alarm outbox not durable: " + *p);
  if (state_save_problem_) out.push_back("alarm states not saved: " + *state_save_problem_);
  if (state_load_problem_) out.push_back(*state_load_problem_);
  if (history_problem_) out.push_back("trip history: " + *history_problem_);
  return out;
}

// Retries what failed, then says on daemon/storage whether the state directory holds the
// service's state. The saved-states read failure at start counts once: it raises the alarm
// (which an operator then sees and acknowledges) and is cleared by the next healthy check.
void Daemon::check_storage(double now_s, std::vector<wire::OutMessage>& out) {
  if (!outbox_->durable()) {
    std::size_t found = 0;
    if (outbox_->retry(&found)) logger_->info("outbox: the journal {} holds every pending event again", outbox_->file());
    if (found > 0) {
      // A journal unread at start, read now: its events are published as after a connection.
      logger_->info("outbox: {} pending alarm events from an earlier run read from {}", found, outbox_->file());
      monitor_->reserve_event_ids_through(outbox_->max_id());
      if (client_->connected()) republish_pending();
    }
  }
  if (state_save_problem_) save_state();
  if (config_->history.enabled && history_problem_ && now_s >= history_retry_s_) open_history(now_s);
  if (history_) {
    // A trip the history could not write (SQLITE_FULL, SQLITE_IOERR): a problem until a later
    // trip is written.
    const history::HistoryCounters& c = history_->history().counters();
    if (c.write_failures > history_counters_.write_failures && c.trips_written == history_counters_.trips_written)
      history_write_problem_ = history_->history().last_error();
    else if (c.trips_written > history_counters_.trips_written)
      history_write_problem_.reset();
    history_counters_ = c;
  }
  std::vector<std::string> problems = storage_problems();
  if (history_write_problem_) problems.push_back("trip history: cannot write a trip: " + *history_write_problem_);
  std::string detail;
  for (const std::string& p : problems) detail += (detail.empty() ? "" : "; ") + p;
  if (problems.empty()) detail = "the state directory " + config_->state_dir + " holds the service's state";
  if (!problems.empty() && detail != storage_logged_) logger_->error("daemon/storage: {}", detail);
  storage_logged_ = problems.empty() ? std::string() : detail;
  monitor_->report_daemon_condition("storage", !problems.empty(), detail, now_s, out);
  state_load_problem_.reset();
}

}  // namespace catenary::daemon
