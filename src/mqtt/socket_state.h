// The state of the socket libmosquitto connects with (internal to catenary_mqtt).
#pragma once

#include <string>

namespace catenary::mqtt::detail {

// Why the socket `fd` of a pending attempt is dead, or empty while it lives (or fd < 0).
// libmosquitto 2.0.11 does not notice a refused connect while its TLS handshake is pending
// (SSL_connect keeps reporting SSL_ERROR_SYSCALL, taken as "try again"): without this the
// attempt would sit until connect_timeout_s.
std::string dead_socket_reason(int fd);

// Makes poll() and select() report `fd` readable only once `bytes` are waiting (SO_RCVLOWAT;
// an end of stream or an error still wakes at once). False if the socket refused.
bool set_receive_low_water(int fd, int bytes);

// The bytes received on `fd` and not yet read (FIONREAD), 0 when unknown.
int unread_bytes(int fd);

// A wakeup another thread can give a poll (an eventfd): -1 when none could be made.
class WakeFd {
 public:
  WakeFd();
  ~WakeFd();
  WakeFd(const WakeFd&) = delete;
  WakeFd& operator=(const WakeFd&) = delete;
  int fd() const { return fd_; }
  void wake() const;   // any thread
  void drain() const;  // the polling thread, once woken

 private:
  int fd_ = -1;
};

// One wait of the network thread: `socket` readable (with SO_RCVLOWAT: that much waiting,
// its end or an error) or writable (when `want_write`: the caller then asks the library
// whether it still wants to write), `wake` woken, or timeout_ms over.
struct SocketWait {
  bool failed = false;  // poll() failed (errno says why; EINTR is not a failure)
  bool readable = false, woken = false;
};
SocketWait wait_socket(int socket, bool want_write, const WakeFd& wake, int timeout_ms);

}  // namespace catenary::mqtt::detail
