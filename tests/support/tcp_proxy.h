// Test support: a TCP forwarder on a loopback port to another loopback port, whose link the
// test can cut (every connection through it closed at once, new ones refused) and restore:
// a network cut between two processes that stay up, e.g. a broker and the bridge to it.
#pragma once

#include <atomic>
#include <cstddef>
#include <mutex>
#include <thread>

namespace catenary::test {

class TcpProxy {
 public:
  // Listens on 127.0.0.1:<a free port> and forwards each connection to 127.0.0.1:upstream_port.
  explicit TcpProxy(int upstream_port);
  ~TcpProxy();
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;

  bool listening() const { return port_ > 0; }
  int port() const { return port_; }
  // Closes every connection through it and its listening socket (a connect is refused) until
  // restore(), which listens on the same port again; false when it cannot bind it.
  void cut();
  bool restore();
  std::size_t connections_accepted() const { return accepted_; }

 private:
  void run();
  bool listen_again();

  int upstream_port_;
  int port_ = -1;
  std::atomic<int> listen_fd_{-1};
  std::atomic<bool> stop_{false};
  std::atomic<bool> cut_requested_{false};
  std::atomic<bool> cut_done_{false};
  std::atomic<std::size_t> accepted_{0};
  std::mutex mu_;  // listen_again() against the thread
  std::thread thread_;
};

}  // namespace catenary::test
