#include "catenary/web/curve_worker.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>

namespace catenary::web {

namespace {
double clock_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

CurveWorker::CurveWorker() : thread_([this] { run(); }) {}

CurveWorker::~CurveWorker() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void CurveWorker::request(int catenary, const std::string& key, AmplitudeCurveInput input, double now_s,
                          double min_interval_s) {
  std::lock_guard lock(mu_);
  if (const auto r = running_.find(catenary); r != running_.end() && r->second == key) return;
  if (const auto w = waiting_.find(catenary); w != waiting_.end() && w->second.key == key) return;
  if (const auto c = cache_.find(catenary); c != cache_.end()) {
    if (c->second.key == key) return;
    if (now_s - c->second.computed_s < min_interval_s) return;
  }
  waiting_[catenary] = Pending{key, std::move(input), now_s};
  cv_.notify_all();
}

std::optional<CachedCurve> CurveWorker::cached(int catenary) const {
  std::lock_guard lock(mu_);
  const auto it = cache_.find(catenary);
  if (it == cache_.end()) return std::nullopt;
  return it->second;
}

std::string CurveWorker::pending_key(int catenary) const {
  std::lock_guard lock(mu_);
  if (const auto r = running_.find(catenary); r != running_.end()) return r->second;
  if (const auto w = waiting_.find(catenary); w != waiting_.end()) return w->second.key;
  return {};
}

void CurveWorker::run() {
  // Linux: a thread's nice value is its own (setpriority on its thread id).
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  std::unique_lock lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || !waiting_.empty(); });
    if (stop_) return;
    // The oldest request first, so that no catenary waits behind the others forever.
    auto next = waiting_.begin();
    for (auto it = waiting_.begin(); it != waiting_.end(); ++it)
      if (it->second.requested_s < next->second.requested_s) next = it;
    const int catenary = next->first;
    Pending job = std::move(next->second);
    waiting_.erase(next);
    running_[catenary] = job.key;
    lock.unlock();
    const double t0 = clock_s();
    AmplitudeCurve curve = amplitude_curve(job.input);
    const double t1 = clock_s();
    lock.lock();
    running_.erase(catenary);
    cache_[catenary] = CachedCurve{job.key, std::move(curve), t1, t1 - t0};
  }
}

}  // namespace catenary::web
