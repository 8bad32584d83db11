// cellbench-sim: simulated cell devices behind real sockets. One line per device subcommand.
#include <CLI/CLI.hpp>

#include "krc_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cellbench-sim: simulated cell devices on real sockets", "cellbench-sim"};
  app.require_subcommand(1);
  cellbench::sim::add_krc_command(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
