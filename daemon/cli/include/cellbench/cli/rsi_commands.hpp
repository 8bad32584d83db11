#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers `cellbench rsi ...` (`rsi listen`: commissioning check of the RSI link).
void add_rsi_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
