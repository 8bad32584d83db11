// cellbenchd: the test-cell daemon. See docs/config.md and docs/api.md.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>

#include "cellbench/cell/cell_devices.hpp"
#include "cellbench/daemon/config_error.hpp"
#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/debug_methods.hpp"
#include "cellbench/daemon/service_watchdog.hpp"
#include "cellbench/daemon/storage_error.hpp"
#include "cellbench/daemon/systemd_notifier.hpp"
#include "cellbench/interlocks/cell_interlocks.hpp"
#include "cellbench/orchestrator/run_orchestrator.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE: cannot open storage or bind the sockets
constexpr int kExitSoftware = 70;

/// True when stderr is the journal stream systemd connected (JOURNAL_STREAM is "dev:inode").
bool stderr_is_journal() {
  const char* js = std::getenv("JOURNAL_STREAM");  // NOLINT(concurrency-mt-unsafe): at start
  if (js == nullptr) return false;
  struct stat st {};
  if (fstat(2, &st) != 0) return false;
  unsigned long long dev = 0;
  unsigned long long ino = 0;
  if (std::sscanf(js, "%llu:%llu", &dev, &ino) != 2) return false;
  return dev == static_cast<unsigned long long>(st.st_dev) &&
         ino == static_cast<unsigned long long>(st.st_ino);
}

/// Under systemd: the journal, with syslog priorities per level; otherwise stderr.
std::shared_ptr<spdlog::logger> make_logger(const std::string& target) {
  if (target == "journal" || (target == "auto" && stderr_is_journal())) {
    auto sink = std::make_shared<spdlog::sinks::systemd_sink_mt>("cellbenchd");
    return std::make_shared<spdlog::logger>("cellbenchd", sink);
  }
  auto logger = spdlog::stderr_color_mt("cellbenchd");
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  return logger;
}

int run(int argc, char** argv) {
  CLI::App app{"cellbenchd: robot test-cell measurement daemon", "cellbenchd"};
  std::string config_path;
  bool check = false;
  std::string state_dir;
  std::string socket;
  app.add_option("--config", config_path,
                 "configuration file (default: the embedded config/sim.json)");
  app.add_flag("--check", check, "validate the configuration and exit (0 ok, 78 bad)");
  app.add_option("--state-dir", state_dir, "override daemon.state_dir");
  app.add_option("--socket", socket, "override daemon.socket");
  std::optional<double> time_scale;
  app.add_option("--time-scale", time_scale,
                 "override sim.time_scale (simulated cell only): > 1 runs the simulated world "
                 "faster than real time");
  std::string log_target = "auto";
  app.add_option("--log", log_target, "log to: auto (journal under systemd), console, journal")
      ->check(CLI::IsMember({"auto", "console", "journal"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }

  cellbench::daemon::Config config;
  try {
    config = config_path.empty() ? cellbench::daemon::load_default_config()
                                 : cellbench::daemon::load_config_file(config_path);
    cellbench::daemon::ConfigOverrides overrides;
    if (!state_dir.empty()) overrides.state_dir = state_dir;
    if (!socket.empty()) overrides.socket_path = socket;
    overrides.time_scale = time_scale;
    cellbench::daemon::apply_overrides(config, overrides);
  } catch (const cellbench::daemon::ConfigError& e) {
    std::cerr << e.what() << "cellbenchd: " << e.issues().size()
              << " configuration error(s); not started\n";
    return cellbench::daemon::kExitConfig;
  }
  if (check) {
    std::cout << config.source << ": configuration OK (state_dir " << config.daemon.state_dir
              << ", socket " << config.daemon.socket_path << ")\n";
    return kExitOk;
  }

  auto logger = make_logger(log_target);
  // A client that disconnects mid-write must not kill the daemon.
  std::signal(SIGPIPE, SIG_IGN);
  // A file size limit (RLIMIT_FSIZE) makes writes fail with EFBIG, which the storage handles like a
  // full disk (the run pauses, the data is held); the default action would kill the daemon.
  std::signal(SIGXFSZ, SIG_IGN);
  const cellbench::daemon::SystemdNotifier notifier;
  try {
    cellbench::daemon::Daemon daemon(std::move(config), {true, logger});
    // The device layer registers its status sections and sim.* methods before the control
    // server starts; its ports (devices.robot(), devices.tracker()) serve the run orchestrator.
    // Destroyed before the daemon: links first, then the simulated cell.
    cellbench::cell::CellDevices devices(daemon);
    cellbench::interlocks::CellInterlocks interlocks(daemon);
    // The run orchestrator measures with the device layer's ports; an open interlock stops the
    // robot and pauses the run, and no motion is commanded while one is open.
    cellbench::orchestrator::RunOrchestrator orchestrator(
        daemon, devices.robot(), devices.tracker(),
        cellbench::orchestrator::OrchestratorOptions::from_config(daemon.config()));
    orchestrator.set_motion_permit([&interlocks] { return interlocks.open_reason(); });
    orchestrator.on_run_state(
        [&interlocks](bool running, bool alarm) { interlocks.set_run_state(running, alarm); });
    interlocks.on_open([&notifier, &orchestrator](const std::string& reason) {
      orchestrator.interlock_open(reason);
      notifier.status("running; interlock open: " + reason);
    });
    interlocks.on_close([&notifier] { notifier.status("running; interlocks closed"); });
    cellbench::daemon::ServiceWatchdog watchdog(daemon, notifier);
    // The RSI reply thread must keep looping (it wakes at least every 50 ms): a heartbeat that
    // has not moved for a second means the thread is stuck, and systemd should restart us.
    watchdog.add_check("rsi", [&devices, last = std::optional<std::uint64_t>{},
                               since = std::chrono::steady_clock::now()]() mutable {
      const auto beat = devices.rsi_robot().rsi_heartbeat();
      const auto now = std::chrono::steady_clock::now();
      if (!beat || beat != last) {
        last = beat;
        since = now;
        return std::string();
      }
      return now - since > std::chrono::seconds(1)
                 ? std::string("reply thread stuck (no loop iteration for over 1 s)")
                 : std::string();
    });
    cellbench::daemon::register_debug_methods(
        daemon, [&devices](double s) { return devices.rsi_robot().debug_stall_rsi(s); });
    daemon.on_stopping([&notifier] { notifier.stopping("stopping"); });
    // Destroyed first: the io thread (status providers, watchdog timer) ends before the
    // components it uses, also when something below throws.
    struct StopDaemonFirst {
      explicit StopDaemonFirst(cellbench::daemon::Daemon& daemon) : d(daemon) {}
      cellbench::daemon::Daemon& d;
      StopDaemonFirst(const StopDaemonFirst&) = delete;
      StopDaemonFirst& operator=(const StopDaemonFirst&) = delete;
      ~StopDaemonFirst() {
        d.request_stop();
        d.wait();
      }
    } stop_daemon_first{daemon};
    devices.start();
    daemon.start();
    orchestrator.start();
    interlocks.start();
    watchdog.start();
    notifier.ready("running; control socket " + daemon.config().daemon.socket_path);
    daemon.wait();
    orchestrator.stop();
    interlocks.stop();
    devices.stop();
  } catch (const cellbench::daemon::StorageError& e) {
    logger->critical("{}", e.what());
    return kExitUnavailable;
  } catch (const std::runtime_error& e) {
    logger->critical("{}", e.what());
    return kExitUnavailable;
  }
  logger->info("cellbenchd stopped");
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "cellbenchd: internal error: " << e.what() << "\n";
    return kExitSoftware;
  }
}
