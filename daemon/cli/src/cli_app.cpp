#include "cellbench/cli/cli_app.hpp"

#include <CLI/CLI.hpp>
#include <exception>
#include <ostream>

#include "cellbench/cli/calib_commands.hpp"
#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/daemon_commands.hpp"
#include "cellbench/cli/iso9283_commands.hpp"
#include "cellbench/cli/report_commands.hpp"
#include "cellbench/cli/rsi_commands.hpp"
#include "cellbench/cli/run_commands.hpp"
#include "cellbench/cli/tracker_commands.hpp"

namespace cellbench::cli {

int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CommandContext ctx{out, err, {}};
  CLI::App app{"cellbench: robot test-cell measurement (ISO 9283, base and tool calibration)",
               "cellbench"};
  app.require_subcommand(1);
  add_calib_commands(app, ctx);
  add_iso9283_commands(app, ctx);
  add_daemon_commands(app, ctx);
  add_run_commands(app, ctx);
  add_report_command(app, ctx);
  add_tracker_commands(app, ctx);
  add_rsi_commands(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // app.exit prints the help of the subcommand asked for, or the error and a usage hint.
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (!ctx.action) {
    err << "cellbench: no command given; run 'cellbench --help'\n";
    return kExitUsage;
  }
  try {
    return ctx.action();
  } catch (const std::exception& e) {
    err << "cellbench: internal error: " << e.what() << "\n";
    return kExitSoftware;
  }
}

}  // namespace cellbench::cli
