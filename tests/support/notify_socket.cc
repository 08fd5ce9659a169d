#include "notify_socket.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace catenary::test {

NotifySocket::NotifySocket(std::string path) : path_(std::move(path)) {
  fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path_.copy(addr.sun_path, sizeof addr.sun_path - 1);
  bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  thread_ = std::thread([this] {
    char buf[4096];
    while (true) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return;
      std::lock_guard lock(mu_);
      messages_.emplace_back(buf, static_cast<size_t>(n));
    }
  });
}

NotifySocket::~NotifySocket() {
  shutdown(fd_, SHUT_RDWR);
  thread_.join();
  close(fd_);
}

std::size_t NotifySocket::count(const std::string& text) const {
  std::lock_guard lock(mu_);
  std::size_t n = 0;
  for (const auto& m : messages_) n += m.find(text) != std::string::npos ? 1 : 0;
  return n;
}

std::vector<std::string> NotifySocket::messages() const {
  std::lock_guard lock(mu_);
  return messages_;
}

}  // namespace catenary::test
