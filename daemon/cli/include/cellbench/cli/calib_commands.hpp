#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers `cellbench calib base|tool|joint`: base registration (plain or --robust), tool
/// calibration with a known base, and the joint base + tool solve.
void add_calib_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
