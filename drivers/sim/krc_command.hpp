#pragma once

namespace CLI {
class App;
}

namespace cellbench::sim {

/// Registers `cellbench-sim krc ...`: the simulated KUKA controller (RSI sender + EKI server).
void add_krc_command(CLI::App& app);

}  // namespace cellbench::sim
