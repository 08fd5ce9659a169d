// Shared by the fuzz targets: a check that stays on in release builds and fails the way
// libFuzzer notices (abort, with the condition on stderr), and the location of the bundled
// configuration the targets read next to the fuzzed document.
#pragma once

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                               \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                    \
    }                                                                                  \
  } while (0)

#ifndef CATENARY_SOURCE_DIR
#error "CATENARY_SOURCE_DIR must be defined (tests/fuzz/CMakeLists.txt does)"
#endif
