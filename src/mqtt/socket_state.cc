#include "socket_state.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

#include "error_text.h"

namespace catenary::mqtt::detail {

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

bool set_receive_low_water(int fd, int bytes) {
  return fd >= 0 && setsockopt(fd, SOL_SOCKET, SO_RCVLOWAT, &bytes, sizeof bytes) == 0;
}

int unread_bytes(int fd) {
  int n = 0;
  if (fd < 0 || ioctl(fd, FIONREAD, &n) != 0) return 0;
  return n;
}

WakeFd::WakeFd() : fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}

WakeFd::~WakeFd() {
  if (fd_ >= 0) close(fd_);
}

void WakeFd::wake() const {
  const std::uint64_t one = 1;
  // Full (2^64 - 2 wakeups not taken) or none: the poll's timeout still comes.
  if (fd_ >= 0 && write(fd_, &one, sizeof one) < 0) return;
}

void WakeFd::drain() const {
  std::uint64_t count = 0;
  if (fd_ >= 0 && read(fd_, &count, sizeof count) < 0) return;  // EAGAIN: nothing to take
}

SocketWait wait_socket(int socket, bool want_write, const WakeFd& wake, int timeout_ms) {
  pollfd fds[2] = {{socket, short(POLLIN | (want_write ? POLLOUT : 0)), 0}, {wake.fd(), POLLIN, 0}};
  SocketWait w;
  if (poll(fds, wake.fd() >= 0 ? 2 : 1, timeout_ms) < 0) {
    w.failed = errno != EINTR;
    return w;
  }
  w.readable = (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0;
  w.woken = (fds[1].revents & POLLIN) != 0;
  return w;
}

}  // namespace catenary::mqtt::detail
