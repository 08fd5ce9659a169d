#include "tcp_proxy.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <utility>
#include <vector>

namespace catenary::test {

namespace {

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  return a;
}

int listen_on(int port, int* bound_port) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a = loopback(port);
  socklen_t len = sizeof a;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(fd, 16) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    return -1;
  }
  *bound_port = ntohs(a.sin_port);
  return fd;
}

// Copies what is readable on `from` to `to`; false at EOF or an error.
bool pump(int from, int to) {
  std::array<char, 16384> buf;
  const ssize_t n = read(from, buf.data(), buf.size());
  if (n <= 0) return n < 0 && (errno == EINTR || errno == EAGAIN);
  for (ssize_t done = 0; done < n;) {
    const ssize_t w = write(to, buf.data() + done, static_cast<size_t>(n - done));
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += w;
  }
  return true;
}

}  // namespace

TcpProxy::TcpProxy(int upstream_port) : upstream_port_(upstream_port) {
  int port = -1;
  const int fd = listen_on(0, &port);
  if (fd < 0) return;
  listen_fd_ = fd;
  port_ = port;
  thread_ = std::thread([this] { run(); });
}

TcpProxy::~TcpProxy() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
}

void TcpProxy::cut() {
  cut_done_ = false;
  cut_requested_ = true;
  while (thread_.joinable() && !cut_done_) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

bool TcpProxy::restore() {
  std::lock_guard lock(mu_);
  if (listen_fd_ >= 0) return true;
  for (int attempt = 0; attempt < 100; ++attempt) {
    int port = -1;
    const int fd = listen_on(port_, &port);
    if (fd >= 0) {
      listen_fd_ = fd;
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// One thread: poll over the listening socket and both ends of every connection; what comes
// in on one end goes out on the other; either end closing closes both.
void TcpProxy::run() {
  std::vector<std::pair<int, int>> links;  // client, upstream
  auto close_link = [](std::pair<int, int>& l) {
    close(l.first);
    close(l.second);
    l = {-1, -1};
  };
  while (!stop_) {
    if (cut_requested_.exchange(false)) {
      for (auto& l : links) close_link(l);
      links.clear();
      std::lock_guard lock(mu_);
      if (listen_fd_ >= 0) close(listen_fd_);
      listen_fd_ = -1;
      cut_done_ = true;
    }
    std::vector<pollfd> fds;
    int lfd;
    {
      std::lock_guard lock(mu_);
      lfd = listen_fd_;
    }
    if (lfd >= 0) fds.push_back({lfd, POLLIN, 0});
    const std::size_t first_link = fds.size();
    for (const auto& l : links) {
      fds.push_back({l.first, POLLIN, 0});
      fds.push_back({l.second, POLLIN, 0});
    }
    if (poll(fds.data(), fds.size(), 20) <= 0) continue;
    if (lfd >= 0 && (fds[0].revents & POLLIN)) {
      const int c = accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) {
        const int u = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_in a = loopback(upstream_port_);
        if (u >= 0 && connect(u, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
          links.emplace_back(c, u);
          ++accepted_;
        } else {
          close(c);
          if (u >= 0) close(u);
        }
      }
    }
    for (std::size_t i = 0; i + first_link < fds.size() && i / 2 < links.size(); i += 2) {
      auto& l = links[i / 2];
      const short rc = fds[first_link + i].revents, ru = fds[first_link + i + 1].revents;
      bool ok = true;
      if (rc & (POLLIN | POLLHUP | POLLERR)) ok = pump(l.first, l.second);
      if (ok && (ru & (POLLIN | POLLHUP | POLLERR))) ok = pump(l.second, l.first);
      if (!ok) close_link(l);
    }
    std::erase_if(links, [](const auto& l) { return l.first < 0; });
  }
  for (auto& l : links) close_link(l);
}

}  // namespace catenary::test
