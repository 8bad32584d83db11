#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers the commands that start, steer and read runs of a running cellbenchd:
/// `calibrate KIND`, `test NAME` (both follow the run with a progress display), `pause`,
/// `resume`, `abort`, `results RUN` and `export RUN DIR`.
void add_run_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
