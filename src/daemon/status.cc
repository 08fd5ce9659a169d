// What the daemon says about itself: systemd's STATUS= line and the rate-bounded summary of
// bad input in the log.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <sstream>

#include <spdlog/spdlog.h>

#include "catenary/daemon/daemon.h"

namespace catenary::daemon {

namespace {
// At most one bad-input summary line per this.
constexpr double kSummaryPeriodS = 30;
}  // namespace

std::string Daemon::status_line() const {
  const mqtt::Stats s = client_->stats();
  const service::MonitorCounters& m = monitor_->counters();
  const ingest::IngestCounters in = monitor_->ingest_counters();
  std::uint64_t rejected = 0;
  for (auto r : in.rejected) rejected += r;
  std::size_t active = 0;
  for (const auto& a : monitor_->alarm_snapshot().alarms) active += a.state.active ? 1 : 0;
  std::ostringstream o;
  o << (client_->connected() ? "connected to " : "not connected to ") << client_options_.host << ":"
    << client_options_.port;
  // Without a connection: how long it has been trying, so that a daemon waiting for its
  // broker does not look hung (the client logs the same at most every outage_log_interval_s).
  if (!client_->connected() && s.attempts_in_outage > 0) {
    o << " (attempt " << s.attempts_in_outage;
    if (s.next_attempt) {
      const double next_s =
          std::max(0.0, std::chrono::duration<double>(*s.next_attempt - std::chrono::steady_clock::now()).count());
      o << ", next in " << std::fixed << std::setprecision(1) << next_s << std::defaultfloat << std::setprecision(6) << " s";
    } else {
      o << " under way";
    }
    o << ")";
  }
  o << "; messages " << in.messages << " (" << rejected << " bad); alarms active "
    << active << "; events " << m.alarm_transitions << ", pending " << outbox_->pending_count()
    << "; predictions " << m.predictions_applied << "; connects " << s.connects << "; installation "
    << origin_.installation_id << " run " << origin_.run;
  // Messages the client dropped before the pipeline read them (not in "messages").
  if (s.dropped_oversize + s.dropped_inbox_full > 0)
    o << "; dropped " << s.dropped_oversize + s.dropped_inbox_full << " (oversize " << s.dropped_oversize
      << ", inbox full " << s.dropped_inbox_full << ")";
  if (const auto refused = delivery_failures_.load()) o << "; events refused by the broker " << refused;
  if (const auto failed = outbox_mark_failures_.load() + counters_.outbox_failures + counters_.state_save_failures)
    o << "; STATE DIRECTORY WRITE FAILURES " << failed;
  if (!outbox_->durable()) o << "; OUTBOX IN MEMORY ONLY";
  return o.str();
}

// Bad input: the first at once, then one summary line at most every kSummaryPeriodS, with
// the reasons and their counts.
void Daemon::log_bad_input(double now_s) {
  if (now_s - last_summary_s_ < kSummaryPeriodS) return;
  const ingest::IngestCounters in = monitor_->ingest_counters();
  std::string reasons;
  std::uint64_t total = 0;
  for (std::size_t r = 0; r < ingest::kRejectionCount; ++r) {
    const std::uint64_t d = in.rejected[r] - summarised_rejected_[r];
    if (d == 0) continue;
    total += d;
    reasons += (reasons.empty() ? "" : ", ") + std::string(ingest::rejection_name(static_cast<ingest::Rejection>(r))) +
               " " + std::to_string(d);
  }
  summarised_rejected_ = in.rejected;
  const mqtt::Stats s = client_->stats();
  const std::uint64_t dropped = s.dropped_oversize + s.dropped_inbox_full;
  if (dropped != summarised_dropped_) {
    reasons += (reasons.empty() ? "" : ", ") + std::string("dropped by the client (oversize or inbox full) ") +
               std::to_string(dropped - summarised_dropped_);
    total += dropped - summarised_dropped_;
    summarised_dropped_ = dropped;
  }
  if (total > 0) {
    logger_->warn("{} bad input messages (since {:.0f} s ago at most): {}; next summary in {:.0f} s at the earliest",
                  total, std::min(now_s - last_summary_s_, now_s - started_s_), reasons, kSummaryPeriodS);
    last_summary_s_ = now_s;
  }
}

}  // namespace catenary::daemon
