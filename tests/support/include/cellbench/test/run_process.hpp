#pragma once

#include <string>
#include <vector>

namespace cellbench::test {

/// What a finished child process left behind.
struct ProcessResult {
  int exit_code = -1;  ///< exit status, or 128 + signal number if it was killed
  std::string out;
  std::string err;
};

/// Runs `argv[0]` with the given arguments (no shell), feeds it no input, waits for it to exit and
/// captures stdout and stderr.
ProcessResult run_process(const std::vector<std::string>& argv);

}  // namespace cellbench::test
