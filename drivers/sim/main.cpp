// cellbench-sim: the simulated devices of a test cell, one subcommand each (registered below,
// one line per device; each lives in its own <device>_command.cpp).
#include <CLI/CLI.hpp>

#include "tracker_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cellbench-sim: simulated cell devices speaking their real wire protocols",
               "cellbench-sim"};
  app.require_subcommand(1);
  int status = 0;
  cellbench::sim::add_tracker_command(app, status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return status;
}
