#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers `cellbench iso9283 cube|pose|path` (test cube geometry and offline analysis).
void add_iso9283_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
