#include "tcp_probe.h"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "error_text.h"

namespace catenary::mqtt::detail {

bool tcp_probe(const std::string& host, int port, std::chrono::milliseconds timeout,
               std::chrono::milliseconds slice, const std::atomic<bool>& stop,
               const std::function<void()>& tick, std::string* why) {
  using Clock = std::chrono::steady_clock;
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string service = std::to_string(port);
  const int gai = getaddrinfo(host.c_str(), service.c_str(), &hints, &res);
  if (gai != 0) {
    *why = "cannot resolve " + host + ": " + gai_strerror(gai);
    return false;
  }
  const auto deadline = Clock::now() + timeout;
  const int slice_ms = static_cast<int>(slice.count());
  std::string last = "no address";
  bool ok = false;
  for (addrinfo* ai = res; ai != nullptr && !ok && !stop.load(); ai = ai->ai_next) {
    const int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                          ai->ai_protocol);
    if (fd < 0) {
      last = errno_text(errno);
      continue;
    }
    int err = connect(fd, ai->ai_addr, ai->ai_addrlen) == 0 ? 0 : errno;
    if (err == EINPROGRESS) {
      err = ETIMEDOUT;
      while (!stop.load() && Clock::now() < deadline) {
        pollfd pfd{fd, POLLOUT, 0};
        if (poll(&pfd, 1, slice_ms) > 0) {
          socklen_t len = sizeof err;
          if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) err = errno;
          break;
        }
        tick();
      }
    }
    close(fd);
    if (err == 0)
      ok = true;
    else
      last = errno_text(err);
  }
  freeaddrinfo(res);
  if (!ok) *why = last;
  return ok;
}

std::string dead_socket_reason(int fd) {
  if (fd < 0) return {};
  int err = 0;
  socklen_t len = sizeof err;
  if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err != 0) return errno_text(err);
  tcp_info info{};
  len = sizeof info;
  if (getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &len) == 0 && info.tcpi_state == TCP_CLOSE)
    return "connection refused or reset";
  return {};
}

}  // namespace catenary::mqtt::detail
