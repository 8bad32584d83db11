#pragma once

namespace CLI {
class App;
}

namespace cellbench::sim {

/// Registers `cellbench-sim tracker ...`; the command's exit status is written to `status`.
void add_tracker_command(CLI::App& app, int& status);

}  // namespace cellbench::sim
