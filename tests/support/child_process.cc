#include "child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <thread>
#include <utility>

#include "eventually.h"
#include "text_file.h"

extern char** environ;

namespace catenary::test {

namespace {

bool systemd_variable(const std::string& v) {
  return v.rfind("NOTIFY_SOCKET=", 0) == 0 || v.rfind("WATCHDOG_", 0) == 0 || v.rfind("JOURNAL_STREAM=", 0) == 0 ||
         v.rfind("INVOCATION_ID=", 0) == 0;
}

}  // namespace

ChildProcess::ChildProcess(std::vector<std::string> argv, std::string log, std::vector<std::string> extra_env)
    : ChildProcess(std::move(argv), Output{std::move(log), {}, false}, std::move(extra_env)) {}

ChildProcess::ChildProcess(std::vector<std::string> argv, Output output, std::vector<std::string> extra_env)
    : output_(std::move(output)) {
  if (argv.empty()) return;
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);

  const int flags = O_WRONLY | O_CREAT | (output_.truncate ? O_TRUNC : O_APPEND);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, output_.out.c_str(), flags, 0644);
  if (output_.err.empty())
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  else
    posix_spawn_file_actions_addopen(&fa, 2, output_.err.c_str(), flags, 0644);

  std::vector<std::string> env = std::move(extra_env);
  for (char** e = environ; *e; ++e) {
    std::string v = *e;
    if (!systemd_variable(v)) env.push_back(std::move(v));
  }
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);

  if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), envp.data()) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&fa);
}

ChildProcess::~ChildProcess() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
  }
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0) ::kill(pid_, sig);
}

int ChildProcess::wait(std::chrono::milliseconds timeout) { return wait_until(timeout, false); }

int ChildProcess::wait_or_kill(std::chrono::milliseconds timeout) { return wait_until(timeout, true); }

int ChildProcess::wait_until(std::chrono::milliseconds timeout, bool kill_on_timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (pid_ > 0) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      if (!kill_on_timeout) return -1;
      ::kill(pid_, SIGKILL);
      while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
      return -2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

bool ChildProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) pid_ = -1;
  return r == 0;
}

std::string ChildProcess::log() const { return read_text(output_.out); }

bool ChildProcess::log_contains(const std::string& text, std::chrono::milliseconds timeout) const {
  return eventually([&] { return log().find(text) != std::string::npos; }, timeout);
}

std::size_t ChildProcess::count_in_log(const std::string& text) const {
  const std::string l = log();
  std::size_t n = 0;
  for (auto p = l.find(text); p != std::string::npos; p = l.find(text, p + 1)) ++n;
  return n;
}

std::vector<std::string> command_line(std::string program, std::vector<std::string> args) {
  std::vector<std::string> argv;
  argv.reserve(args.size() + 1);
  argv.push_back(std::move(program));
  for (auto& a : args) argv.push_back(std::move(a));
  return argv;
}

int run_bounded(std::vector<std::string> argv, ChildProcess::Output output, std::chrono::milliseconds timeout) {
  ChildProcess child(std::move(argv), std::move(output));
  if (!child.started()) return -3;
  return child.wait_or_kill(timeout);
}

int run_bounded(std::vector<std::string> argv, const std::string& log, std::chrono::milliseconds timeout) {
  return run_bounded(std::move(argv), ChildProcess::Output{log, {}, false}, timeout);
}

}  // namespace catenary::test
