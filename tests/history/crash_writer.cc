// Writes trips into a history file until it is killed, printing "committed <id>" (flushed)
// after each commit: the crash test SIGKILLs it mid-write and checks what survived.
//   history_crash_writer FILE
#include <cstdio>
#include <string>

#include "catenary/history/store.h"
#include "history_test_support.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: history_crash_writer FILE\n");
    return 2;
  }
  std::string error;
  auto store = catenary::history::Store::open(argv[1], catenary::history::OpenMode::kReadWrite, &error);
  if (!store) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  for (int i = 0;; ++i) {
    // Big trips (many ropes, long messages) so that a kill often lands inside a write.
    catenary::history::TripRecord t = catenary::history::testing::make_trip(i, 40, 3);
    for (auto& a : t.alarms) a.message = std::string(2000, 'x');
    const auto id = store->add_trip(t);
    if (!id) {
      std::fprintf(stderr, "%s\n", store->error().c_str());
      return 1;
    }
    std::printf("committed %lld\n", static_cast<long long>(*id));
    std::fflush(stdout);
  }
}
