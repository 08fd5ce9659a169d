// Test support: what a test does when a program it needs (mosquitto, mosquitto_passwd,
// openssl, systemd-analyze...) is missing. Outside CI it skips, saying what is missing; under
// CI=true it FAILS, so that a CI image without the tool cannot pass by skipping.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace catenary::test {

// True when the environment variable CI is "true" (GitHub Actions, GitLab CI and most others
// set it so).
bool running_in_ci();

// True when `program` is executable: a path (with a '/') as given, else found on PATH.
bool program_available(const std::string& program);

}  // namespace catenary::test

// Skips the test (fails it under CI=true) unless `available`; `what` names the missing piece.
// Usable in SetUp() and in a test body (it returns from either).
#define CATENARY_REQUIRE(available, what)                                                      \
  do {                                                                                         \
    if (!(available)) {                                                                        \
      if (::catenary::test::running_in_ci())                                                   \
        GTEST_FAIL() << "missing " << what << " (CI=true: a missing tool fails the test)";     \
      else                                                                                     \
        GTEST_SKIP() << "missing " << what;                                                    \
    }                                                                                          \
  } while (0)

// The same for a program by name ("openssl", "mosquitto_passwd").
#define CATENARY_REQUIRE_PROGRAM(program) \
  CATENARY_REQUIRE(::catenary::test::program_available(program), "the program " << program)
