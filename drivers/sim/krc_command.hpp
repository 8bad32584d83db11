#pragma once

#include <cstdint>
#include <string>

#include "cellbench/sim_krc/sim_krc.hpp"

namespace CLI {
class App;
}

namespace cellbench::sim {

/// The options of `cellbench-sim krc` (shared with `cellbench-sim cell`).
struct KrcOptions {
  std::string rsi_target = "127.0.0.1:49152";
  std::string rsi_config;
  std::string sentype;
  int cycle_ms = 4;
  int rsi_timeout = 100;
  int precision = 4;
  bool no_rsi = false;
  bool rsi_restart = false;
  std::string eki_bind = "127.0.0.1";
  int eki_port = 54600;
  bool no_eki = false;
  double time_scale = 1.0;
  std::uint64_t seed = 1;
  bool ideal = false;
  double duration_s = 0.0;
};

/// Registers the KRC options (--rsi-target ... --seed, --ideal, --duration) on `cmd`.
void add_krc_options(CLI::App& cmd, KrcOptions& o);
/// The simulator configuration for `o` (loads --rsi-config; throws on bad values).
sim_krc::SimKrcConfig make_krc_config(const KrcOptions& o);

/// Registers `cellbench-sim krc ...`: the simulated KUKA controller (RSI sender + EKI server).
void add_krc_command(CLI::App& app);

}  // namespace cellbench::sim
