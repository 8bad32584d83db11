#pragma once

#include <iosfwd>

namespace cellbench::cli {

/// Runs the cellbench command line: parses argv, runs the chosen command, returns the exit status
/// (see ExitCode). Never throws.
int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace cellbench::cli
