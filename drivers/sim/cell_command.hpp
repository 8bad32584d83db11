#pragma once

namespace CLI {
class App;
}

namespace cellbench::sim {

/// Registers `cellbench-sim cell ...`: the simulated KRC (RSI + EKI) and the simulated tracker in
/// one process, the tracker observing the KRC's true TCP on the KRC's simulated clock.
void add_cell_command(CLI::App& app);

}  // namespace cellbench::sim
