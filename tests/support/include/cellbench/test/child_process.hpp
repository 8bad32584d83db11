#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace cellbench::test {

/// A program running in the background for a test (e.g. cellbenchd). Its stdin is /dev/null,
/// stdout and stderr are appended to `log_path` ("" = /dev/null). The destructor SIGKILLs and
/// reaps it if it is still running, so a failing test never leaves a process behind.
class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> argv, std::string log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&&) = delete;
  ChildProcess& operator=(ChildProcess&&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// True until the exit has been collected (by exited() or wait_exit()).
  [[nodiscard]] bool running() const { return pid_ > 0; }
  /// Sends `sig`; no-op once the exit has been collected.
  void signal(int sig) const;
  /// Collects the exit if it has happened: the exit status, or 128 + signal number.
  std::optional<int> exited();
  /// Waits up to `timeout` for the exit (see exited()); nothing on timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  /// The exit status collected last, if any.
  [[nodiscard]] std::optional<int> exit_status() const { return status_; }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

}  // namespace cellbench::test
