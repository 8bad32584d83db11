#pragma once

#include <chrono>
#include <string>

namespace cellbench::daemon {

/// sd_notify(3) for cellbenchd under systemd (Type=notify): READY, STATUS, WATCHDOG, STOPPING.
/// Inactive (every call a no-op) when NOTIFY_SOCKET is not set, i.e. outside systemd. Thread-safe
/// (each message is one datagram).
class SystemdNotifier {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC/WATCHDOG_PID from the environment (left in place).
  SystemdNotifier();

  [[nodiscard]] bool active() const { return active_; }
  /// The service's WatchdogSec (0 when systemd does not watch this process).
  [[nodiscard]] std::chrono::microseconds watchdog_timeout() const { return watchdog_; }

  void ready(const std::string& status) const;
  void status(const std::string& status) const;
  void watchdog() const;
  void stopping(const std::string& status) const;

 private:
  void send(const std::string& message) const;

  bool active_ = false;
  std::chrono::microseconds watchdog_{0};
};

}  // namespace cellbench::daemon
