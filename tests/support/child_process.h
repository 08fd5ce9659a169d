// Test support: a built program (catenaryd, a tool) as a child process of the test, with its
// output in files the test reads.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace catenary::test {

// posix_spawn of argv[0] (a path: not looked up on PATH) with stdin from /dev/null and its
// output in files. The environment is the test's without the systemd variables
// (NOTIFY_SOCKET, WATCHDOG_*, JOURNAL_STREAM, INVOCATION_ID: a test run by systemd must not
// make the child talk to that service manager or log for its journal), preceded by
// `extra_env` ("NAME=value", passed as given). SIGKILLed and reaped by the destructor if still
// running, so nothing outlives a failed test.
class ChildProcess {
 public:
  struct Output {
    std::string out;        // stdout, and stderr too when `err` is empty
    std::string err;        // stderr in a file of its own
    bool truncate = false;  // start the files empty (default: append to them)
  };

  // stdout and stderr appended to `log`.
  ChildProcess(std::vector<std::string> argv, std::string log, std::vector<std::string> extra_env = {});
  ChildProcess(std::vector<std::string> argv, Output output, std::vector<std::string> extra_env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  // Its process id (for /proc/<pid>/...), -1 when it did not start; stale once reaped.
  pid_t pid() const { return pid_; }
  void signal(int sig) const;
  // The exit status; -1 when it was killed by a signal, or when it is still running after
  // `timeout` (it then goes on running), or when it was already reaped (by running()).
  int wait(std::chrono::milliseconds timeout);
  // As wait(), but still running after `timeout` gives -2, and it is then SIGKILLed and reaped.
  int wait_or_kill(std::chrono::milliseconds timeout);
  // True while it runs; reaps it once it has exited (its status is not kept).
  bool running();

  // The output so far (the stdout file).
  std::string log() const;
  // True once the output contains `text`, polling until `timeout`.
  bool log_contains(const std::string& text, std::chrono::milliseconds timeout) const;
  // How often `text` occurs in the output so far.
  std::size_t count_in_log(const std::string& text) const;

 private:
  int wait_until(std::chrono::milliseconds timeout, bool kill_on_timeout);

  Output output_;
  pid_t pid_ = -1;
};

// {program, args...}: the argv of a ChildProcess running `program`.
std::vector<std::string> command_line(std::string program, std::vector<std::string> args);

// Runs a program to completion, bounded, as a ChildProcess: its exit status; -1 when killed by
// a signal; -2 when still running after `timeout` (it is then killed); -3 when it could not be
// started.
int run_bounded(std::vector<std::string> argv, ChildProcess::Output output, std::chrono::milliseconds timeout);
// stdout and stderr appended to `log`.
int run_bounded(std::vector<std::string> argv, const std::string& log, std::chrono::milliseconds timeout);

}  // namespace catenary::test
