#include "library.h"

#include <mosquitto.h>

#include <csignal>

namespace catenary::mqtt::detail {

namespace {
struct Library {
  Library() {
    std::signal(SIGPIPE, SIG_IGN);
    mosquitto_lib_init();
  }
  ~Library() { mosquitto_lib_cleanup(); }
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;
};
}  // namespace

void ensure_library() {
  // A function-local static: initialised once, thread-safely; destroyed at exit, after
  // every client that was created after it (clients must not outlive main()).
  static Library library;
}

}  // namespace catenary::mqtt::detail
