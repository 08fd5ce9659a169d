// Raw TCP checks the network thread makes around libmosquitto (internal to catenary_mqtt).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

namespace catenary::mqtt::detail {

// A non-blocking TCP connect to each address of host:port in turn, bounded by `timeout` and
// by `stop`, calling `tick` after every `slice` of waiting (the watchdog's progress). True when
// one address accepted; otherwise false with `why` (the resolver's or the last connect error).
// The name is resolved with getaddrinfo() on the calling thread.
bool tcp_probe(const std::string& host, int port, std::chrono::milliseconds timeout,
               std::chrono::milliseconds slice, const std::atomic<bool>& stop,
               const std::function<void()>& tick, std::string* why);

// Why the socket `fd` of a pending attempt is dead, or empty while it lives (or fd < 0).
// libmosquitto 2.0.11 does not notice a refused connect while its TLS handshake is pending
// (SSL_connect keeps reporting SSL_ERROR_SYSCALL, taken as "try again"): without this the
// attempt would sit until connect_timeout_s.
std::string dead_socket_reason(int fd);

}  // namespace catenary::mqtt::detail
