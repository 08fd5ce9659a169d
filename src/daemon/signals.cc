#include "catenary/daemon/signals.h"

#include <atomic>
#include <csignal>

namespace catenary::daemon {

namespace {

std::atomic<bool> g_stop_signal{false};
std::atomic<bool> g_reload_signal{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int) { g_stop_signal.store(true); }
extern "C" void on_reload_signal(int) { g_reload_signal.store(true); }

}  // namespace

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

bool take_stop_signal() { return g_stop_signal.exchange(false); }
bool stop_signalled() { return g_stop_signal.load(); }
bool take_reload_signal() { return g_reload_signal.exchange(false); }

}  // namespace catenary::daemon
