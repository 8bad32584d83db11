// cellbenchd: the test-cell daemon. See docs/config.md and docs/api.md.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <optional>
#include <string>

#include "cellbench/cell/cell_devices.hpp"
#include "cellbench/daemon/config_error.hpp"
#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/storage_error.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE: cannot open storage or bind the sockets
constexpr int kExitSoftware = 70;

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

  // Console logging to stderr; journald comes with the systemd integration.
  auto logger = spdlog::stderr_color_mt("cellbenchd");
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  // A client that disconnects mid-write must not kill the daemon.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    cellbench::daemon::Daemon daemon(std::move(config), {true, logger});
    // The device layer registers its status sections and sim.* methods before the control
    // server starts; its ports (devices.robot(), devices.tracker()) serve the run orchestrator.
    // Destroyed before the daemon: links first, then the simulated cell.
    cellbench::cell::CellDevices devices(daemon);
    devices.start();
    daemon.start();
    daemon.wait();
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
