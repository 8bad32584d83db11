#include "krc_command.hpp"

#include <signal.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cellbench/sim_krc/rsi_ethernet_config.hpp"
#include "cellbench/sim_krc/sim_krc.hpp"

namespace cellbench::sim {
namespace {

void split_host_port(const std::string& s, std::string& host, std::uint16_t& port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) throw CLI::ValidationError("--rsi-target", "expected HOST:PORT");
  host = s.substr(0, colon);
  const int p = std::stoi(s.substr(colon + 1));
  if (p <= 0 || p > 65535) throw CLI::ValidationError("--rsi-target", "port out of range");
  port = static_cast<std::uint16_t>(p);
}

}  // namespace

sim_krc::SimKrcConfig make_krc_config(const KrcOptions& o) {
  sim_krc::SimKrcConfig cfg;
  cfg.time_scale = o.time_scale;
  cfg.rsi_enabled = !o.no_rsi;
  cfg.eki_enabled = !o.no_eki;
  cfg.eki_bind = o.eki_bind;
  cfg.eki_port = static_cast<std::uint16_t>(o.eki_port);
  cfg.imperfections.seed = o.seed;
  cfg.imperfections.enabled = !o.ideal;
  cfg.rsi.ethernet = o.rsi_config.empty() ? sim_krc::RsiEthernetConfig::cellbench_default()
                                          : sim_krc::RsiEthernetConfig::load_file(o.rsi_config);
  // --rsi-target overrides IP_NUMBER/PORT of the file (the PC this simulator talks to).
  split_host_port(o.rsi_target, cfg.rsi.ethernet.ip_number, cfg.rsi.ethernet.port);
  if (!o.sentype.empty()) cfg.rsi.ethernet.sentype = o.sentype;
  cfg.rsi.cycle_ms = o.cycle_ms;
  cfg.rsi.timeout_cycles = o.rsi_timeout;
  cfg.rsi.precision = o.precision;
  return cfg;
}

namespace {

int run(const KrcOptions& o) {
  const sim_krc::SimKrcConfig cfg = make_krc_config(o);

  // Signals are taken synchronously (sigtimedwait) so that no handler or global flag is needed.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);

  sim_krc::SimKrc krc(cfg);
  krc.start();
  std::cerr << "cellbench-sim krc: EKI on " << o.eki_bind << ":" << krc.eki_port()
            << (cfg.eki_enabled ? "" : " (disabled)") << ", RSI -> " << cfg.rsi.ethernet.ip_number
            << ":" << cfg.rsi.ethernet.port << " every " << o.cycle_ms << " ms"
            << (cfg.rsi_enabled ? "" : " (disabled)") << ", time scale " << o.time_scale
            << ", seed " << o.seed << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  sim_krc::RsiSenderState last = sim_krc::RsiSenderState::kRunning;
  for (;;) {
    const timespec ts{0, 200 * 1000 * 1000};
    const int sig = sigtimedwait(&sigs, nullptr, &ts);
    if (sig == SIGINT || sig == SIGTERM) break;
    if (o.duration_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >=
            o.duration_s) {
      break;
    }
    if (auto* rsi = krc.rsi()) {
      const auto st = rsi->state();
      if (st != last && st != sim_krc::RsiSenderState::kRunning) {
        std::cerr << "cellbench-sim krc: RSI " << sim_krc::to_string(st) << ": " << rsi->message()
                  << "\n";
        if (o.rsi_restart) {
          krc.restart_rsi();
          std::cerr << "cellbench-sim krc: RSI restarted\n";
        }
      }
      last = krc.rsi() ? krc.rsi()->state() : st;
    }
  }
  if (auto* rsi = krc.rsi()) {
    const auto c = rsi->counters();
    const auto l = rsi->reply_latency();
    std::cerr << "cellbench-sim krc: sent " << c.sent << ", on time " << c.on_time << ", late "
              << c.late << ", malformed " << c.malformed << ", reply latency p50 " << l.p50_us
              << " us, p99.9 " << l.p999_us << " us\n";
  }
  krc.stop();
  pthread_sigmask(SIG_UNBLOCK, &sigs, nullptr);
  return 0;
}

}  // namespace

void add_krc_options(CLI::App& cmd, KrcOptions& o) {
  cmd.add_option("--rsi-target", o.rsi_target, "where RSI sends (the PC), HOST:PORT")
      ->capture_default_str();
  cmd.add_option("--rsi-config", o.rsi_config,
                 "RSI_EthernetConfig.xml for SEND/RECEIVE (default: the shipped cellbench one)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--sentype", o.sentype, "override SENTYPE");
  cmd.add_option("--cycle-ms", o.cycle_ms, "RSI cycle: 4 (#IPO_FAST) or 12 (#IPO)")
      ->check(CLI::IsMember({4, 12, 1}))
      ->capture_default_str();
  cmd.add_option("--rsi-timeout", o.rsi_timeout, "ETHERNET Timeout in late cycles")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd.add_option("--precision", o.precision, "ETHERNET Precision (decimals)")
      ->check(CLI::Range(1, 32))
      ->capture_default_str();
  cmd.add_flag("--no-rsi", o.no_rsi, "do not start RSI");
  cmd.add_flag("--rsi-restart", o.rsi_restart, "restart RSI after an RSITimeout");
  cmd.add_option("--eki-bind", o.eki_bind, "EKI server address")->capture_default_str();
  cmd.add_option("--eki-port", o.eki_port, "EKI server port (0: ephemeral)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd.add_flag("--no-eki", o.no_eki, "do not start the EKI server");
  cmd.add_option("--time-scale", o.time_scale, "simulated seconds per real second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "seed of the imperfections")->capture_default_str();
  cmd.add_flag("--ideal", o.ideal, "no imperfections (truth = reported)");
  cmd.add_option("--duration", o.duration_s, "run for this many real seconds (0: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
}

void add_krc_command(CLI::App& app) {
  auto opts = std::make_shared<KrcOptions>();
  CLI::App* sub = app.add_subcommand(
      "krc", "simulated KUKA KRC4: RSI state stream (UDP) and EKI motion server (TCP)");
  add_krc_options(*sub, *opts);
  sub->callback([opts] {
    int code = 0;
    try {
      code = run(*opts);
    } catch (const CLI::Error&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << "cellbench-sim krc: " << e.what() << "\n";
      throw CLI::RuntimeError(65);
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellbench::sim
