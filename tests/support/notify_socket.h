// Test support: a NOTIFY_SOCKET stand-in, a unix datagram socket collecting what sd_notify()
// sends (READY=1, STATUS=..., WATCHDOG=1), so that a test can read catenaryd's STATUS= lines.
// Pass "NOTIFY_SOCKET=" + path() in a ChildProcess's extra environment.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace catenary::test {

class NotifySocket {
 public:
  // Binds `path` (a file name in a test's TempDir; at most 107 bytes) and starts reading.
  explicit NotifySocket(std::string path);
  ~NotifySocket();  // stops reading, closes the socket
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  const std::string& path() const { return path_; }
  // How many datagrams so far contain `text`.
  std::size_t count(const std::string& text) const;
  std::vector<std::string> messages() const;

 private:
  std::string path_;
  int fd_ = -1;
  mutable std::mutex mu_;
  std::vector<std::string> messages_;
  std::thread thread_;
};

}  // namespace catenary::test
