#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers the commands that talk to a running cellbenchd: `status [--watch]` and `runs`.
void add_daemon_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
