// Name resolution off the network thread, so that a name server that does not answer cannot
// stop the loop that feeds the watchdog (internal to catenary_mqtt).
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace catenary::mqtt::detail {

// The numeric addresses of a host, in the resolver's order, or why there are none.
struct Resolution {
  std::vector<std::string> addresses;  // "192.0.2.7", "2001:db8::7"
  std::string error;                   // set when addresses is empty
};

// Blocks for as long as the system resolver takes (getaddrinfo: /etc/hosts, DNS...).
using ResolveFunction = std::function<Resolution(const std::string& host, int port)>;
Resolution resolve_with_getaddrinfo(const std::string& host, int port);

// `host` as a numeric address when it is one ("127.0.0.1", "::1"), found without any lookup.
std::optional<std::string> numeric_address(const std::string& host);

// Runs a ResolveFunction on a thread of its own. The thread is detached: a lookup that hangs
// cannot be cancelled, so neither the network thread nor stop() waits for it; it only writes
// into state that it shares with the Resolver. At most one runs at a time: while one hangs,
// later attempts wait for its answer instead of starting more threads.
class Resolver {
 public:
  explicit Resolver(ResolveFunction resolve = resolve_with_getaddrinfo);

  // Starts resolving host:port, unless a resolution is still running (then it goes on).
  void start(const std::string& host, int port);
  // The answer of the running resolution, waiting at most `timeout`; nullopt while there is
  // none yet (or nothing was started). An answer is returned once.
  std::optional<Resolution> wait(std::chrono::milliseconds timeout);

 private:
  struct State {
    std::mutex mu;
    std::condition_variable cv;
    bool done = false;
    Resolution result;
  };
  ResolveFunction resolve_;
  std::shared_ptr<State> state_;
};

// For tests: while one lives, Resolvers made without an explicit function use `resolve`
// (e.g. a name server that never answers). Not thread-safe with running clients' start().
class ScopedResolveFunction {
 public:
  explicit ScopedResolveFunction(ResolveFunction resolve);
  ~ScopedResolveFunction();
  ScopedResolveFunction(const ScopedResolveFunction&) = delete;
  ScopedResolveFunction& operator=(const ScopedResolveFunction&) = delete;

 private:
  ResolveFunction previous_;
};

// The function a new client resolves with: resolve_with_getaddrinfo unless a test replaced it.
ResolveFunction default_resolve_function();

}  // namespace catenary::mqtt::detail
