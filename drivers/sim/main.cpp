// cellbench-sim: simulated cell devices behind real sockets. One line per device subcommand.
#include <CLI/CLI.hpp>

#include "krc_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cellbench-sim: simulated cell devices on real sockets", "cellbench-sim"};
  app.require_subcommand(1);
  cellbench::sim::add_krc_command(app);
  try {
    app.parse(argc, argv);  // the subcommand runs in its callback
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a device failed to start (65) or ended with an error
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // usage errors: 2, as the cellbench CLI
  }
  return 0;
}
