#include "resolver.h"

#include <netdb.h>
#include <sys/socket.h>

#include <thread>
#include <utility>

namespace catenary::mqtt::detail {

namespace {

std::mutex g_override_mu;
ResolveFunction g_override;

std::string numeric_text(const addrinfo& ai) {
  char text[NI_MAXHOST];
  if (getnameinfo(ai.ai_addr, ai.ai_addrlen, text, sizeof text, nullptr, 0, NI_NUMERICHOST) != 0)
    return {};
  return text;
}

}  // namespace

Resolution resolve_with_getaddrinfo(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string service = std::to_string(port);
  Resolution r;
  const int gai = getaddrinfo(host.c_str(), service.c_str(), &hints, &res);
  if (gai != 0) {
    r.error = gai_strerror(gai);
    return r;
  }
  for (const addrinfo* ai = res; ai != nullptr; ai = ai->ai_next) {
    std::string a = numeric_text(*ai);
    if (!a.empty()) r.addresses.push_back(std::move(a));
  }
  freeaddrinfo(res);
  if (r.addresses.empty()) r.error = "no address";
  return r;
}

std::optional<std::string> numeric_address(const std::string& host) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICHOST;  // never a lookup: fails at once for a name
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0) return std::nullopt;
  std::string a = res ? numeric_text(*res) : std::string();
  freeaddrinfo(res);
  if (a.empty()) return std::nullopt;
  return a;
}

Resolver::Resolver(ResolveFunction resolve) : resolve_(std::move(resolve)) {}

void Resolver::start(const std::string& host, int port) {
  if (state_) {
    std::lock_guard lock(state_->mu);
    if (!state_->done) return;  // still running: its answer is the one awaited
  }
  auto state = std::make_shared<State>();
  state_ = state;
  std::thread([state, resolve = resolve_, host, port] {
    Resolution r = resolve(host, port);
    std::lock_guard lock(state->mu);
    state->result = std::move(r);
    state->done = true;
    state->cv.notify_all();
  }).detach();
}

std::optional<Resolution> Resolver::wait(std::chrono::milliseconds timeout) {
  if (!state_) return std::nullopt;
  std::unique_lock lock(state_->mu);
  if (!state_->cv.wait_for(lock, timeout, [&] { return state_->done; })) return std::nullopt;
  Resolution r = std::move(state_->result);
  lock.unlock();
  state_.reset();
  return r;
}

ScopedResolveFunction::ScopedResolveFunction(ResolveFunction resolve) {
  std::lock_guard lock(g_override_mu);
  previous_ = std::exchange(g_override, std::move(resolve));
}

ScopedResolveFunction::~ScopedResolveFunction() {
  std::lock_guard lock(g_override_mu);
  g_override = std::move(previous_);
}

ResolveFunction default_resolve_function() {
  std::lock_guard lock(g_override_mu);
  return g_override ? g_override : ResolveFunction(resolve_with_getaddrinfo);
}

}  // namespace catenary::mqtt::detail
