#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cellbench::daemon {

class Daemon;
class SystemdNotifier;

/// Feeds the systemd watchdog (WATCHDOG=1) from a timer on the daemon's io thread, every half
/// WatchdogSec: a stuck io loop stops the pings, and so does any failing liveness check (e.g. a
/// device thread that stopped; checks run on the io thread before each ping and return "" when
/// healthy or the problem, which then goes to STATUS). systemd restarts the service when the
/// pings stop. Inactive when systemd does not watch the process. Destroy after Daemon::wait().
class ServiceWatchdog {
 public:
  ServiceWatchdog(Daemon& daemon, const SystemdNotifier& notifier);
  ~ServiceWatchdog();
  ServiceWatchdog(const ServiceWatchdog&) = delete;
  ServiceWatchdog& operator=(const ServiceWatchdog&) = delete;

  /// Before start().
  void add_check(std::string name, std::function<std::string()> check);
  /// Arms the timer (any thread; the first ping follows at once on the io thread).
  void start();
  [[nodiscard]] std::uint64_t pings() const { return pings_.load(); }

 private:
  void tick();

  Daemon& daemon_;
  const SystemdNotifier& notifier_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<std::uint64_t> pings_{0};
};

}  // namespace cellbench::daemon
