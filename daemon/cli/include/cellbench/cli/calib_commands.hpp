#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers `cellbench calib ...` (base registration and, later, tool and joint calibration).
void add_calib_commands(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli
