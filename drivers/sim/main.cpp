// cellbench-sim: the simulated devices of a test cell behind real sockets, one subcommand each
// (registered below, one line per device; each lives in its own <device>_command.cpp).
#include <CLI/CLI.hpp>

#include "cell_command.hpp"
#include "krc_command.hpp"
#include "plc_command.hpp"
#include "tracker_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cellbench-sim: simulated cell devices speaking their real wire protocols",
               "cellbench-sim"};
  app.require_subcommand(1);
  int status = 0;
  cellbench::sim::add_tracker_command(app, status);
  cellbench::sim::add_krc_command(app);
  cellbench::sim::add_cell_command(app);
  cellbench::sim::add_plc_command(app);
  try {
    app.parse(argc, argv);  // the chosen device runs in its subcommand's callback
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a device failed to start (65) or ended with an error
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // usage errors: 2, as the cellbench CLI
  }
  return status;
}
