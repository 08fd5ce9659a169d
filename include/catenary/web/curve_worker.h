// Predicted-amplitude curves computed off the HTTP threads: one worker thread (at nice 10, so
// that it never takes the CPU from catenaryd on a shared machine), the latest request per
// catenary only, the result cached per state key (a curve is recomputed only when the state it
// depends on moved, and then at most every min_interval_s).
#pragma once

#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "catenary/web/amplitude_curve.h"

namespace catenary::web {

struct CachedCurve {
  std::string key;          // the state it was computed for
  AmplitudeCurve curve;
  double computed_s = 0;    // clock time it was finished
  double took_s = 0;        // its computation time
};

class CurveWorker {
 public:
  CurveWorker();
  ~CurveWorker();  // stops after the curve under way (if any)
  CurveWorker(const CurveWorker&) = delete;
  CurveWorker& operator=(const CurveWorker&) = delete;

  // Asks for catenary k's curve in the state `key`. Nothing happens when that key is cached
  // or under way, or when the cached one is younger than min_interval_s; a newer request
  // replaces a waiting one.
  void request(int catenary, const std::string& key, AmplitudeCurveInput input, double now_s,
               double min_interval_s);
  std::optional<CachedCurve> cached(int catenary) const;
  // The key under way or waiting for catenary k, empty if none.
  std::string pending_key(int catenary) const;

 private:
  void run();

  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  struct Pending {
    std::string key;
    AmplitudeCurveInput input;
    double requested_s = 0;
  };
  std::map<int, Pending> waiting_;
  std::map<int, std::string> running_;
  std::map<int, CachedCurve> cache_;
  std::thread thread_;
};

}  // namespace catenary::web
