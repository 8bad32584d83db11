#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers `cellbench tracker ...` (commissioning: `tracker probe`).
void add_tracker_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
