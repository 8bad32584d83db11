#include <iostream>

#include "cellbench/cli/cli_app.hpp"

int main(int argc, char** argv) {
  return cellbench::cli::run_cli(argc, argv, std::cout, std::cerr);
}
