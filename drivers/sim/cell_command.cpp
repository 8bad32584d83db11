#include "cell_command.hpp"

#include <signal.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "cellbench/sim_cell/krc_truth_adapter.hpp"
#include "cellbench/sim_krc/sim_krc.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"
#include "krc_command.hpp"
#include "tracker_command.hpp"

namespace cellbench::sim {
namespace {

constexpr const char* kProgram = "cellbench-sim cell";

struct CellOptions {
  KrcOptions krc;
  TrackerOptions tracker;
};

int run_cell(const CellOptions& o) {
  const sim_krc::SimKrcConfig krc_cfg = make_krc_config(o.krc);
  const sim_tracker::SimTrackerConfig tracker_cfg = make_tracker_config(o.tracker);

  // Signals are taken synchronously (sigtimedwait): block them before any thread starts.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  auto krc = std::make_shared<sim_krc::SimKrc>(krc_cfg);
  krc->start();
  auto adapter = std::make_shared<sim_cell::KrcTruthAdapter>(krc);
  sim_tracker::TrackerSimServer tracker(tracker_cfg, adapter,
                                        o.tracker.pty ? sim_tracker::TrackerSimServer::Link::kPty
                                                      : sim_tracker::TrackerSimServer::Link::kTcp,
                                        o.tracker.tcp_port, adapter->clock());
  try {
    tracker.start();
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": tracker: " << e.what() << "\n";
    krc->stop();
    return 1;
  }
  if (!publish_tracker_link(tracker, o.tracker, kProgram)) {
    tracker.stop();
    krc->stop();
    return 1;
  }
  std::cerr << kProgram << ": EKI on " << o.krc.eki_bind << ":" << krc->eki_port()
            << (krc_cfg.eki_enabled ? "" : " (disabled)") << ", RSI -> "
            << krc_cfg.rsi.ethernet.ip_number << ":" << krc_cfg.rsi.ethernet.port
            << (krc_cfg.rsi_enabled ? "" : " (disabled)") << ", time scale " << o.krc.time_scale
            << "; the tracker observes the KRC's true TCP in simulated time\n";

  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    const timespec tick{0, 200 * 1000 * 1000};
    const int sig = sigtimedwait(&sigs, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) break;
    if (o.krc.duration_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >=
            o.krc.duration_s) {
      break;
    }
    if (o.krc.rsi_restart) {
      if (auto* rsi = krc->rsi(); rsi && rsi->state() != sim_krc::RsiSenderState::kRunning) {
        std::cerr << kProgram << ": RSI " << sim_krc::to_string(rsi->state()) << ": "
                  << rsi->message() << "; restarted\n";
        krc->restart_rsi();
      }
    }
  }
  tracker.stop();  // first: its I/O thread reads the KRC's truth
  unpublish_tracker_link(o.tracker);
  krc->stop();
  pthread_sigmask(SIG_UNBLOCK, &sigs, nullptr);
  const auto c = tracker.counters();
  std::cout << "tracker sim: " << c.commands << " commands, " << c.tracking_replies
            << " tracking replies" << std::endl;
  return 0;
}

}  // namespace

void add_cell_command(CLI::App& app) {
  auto o = std::make_shared<CellOptions>();
  CLI::App* cmd = app.add_subcommand(
      "cell",
      "simulated KRC (RSI + EKI) and NDI tracker in one process; the tracker observes the "
      "KRC's true TCP through --base and --target");
  add_krc_options(*cmd, o->krc);
  add_tracker_device_options(*cmd, o->tracker);
  cmd->add_option("--tracker-seed", o->tracker.seed, "tracker noise seed")->capture_default_str();
  cmd->callback([o] {
    int code = 0;
    try {
      code = run_cell(*o);
    } catch (const CLI::Error&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << kProgram << ": " << e.what() << "\n";
      throw CLI::RuntimeError(65);
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellbench::sim
