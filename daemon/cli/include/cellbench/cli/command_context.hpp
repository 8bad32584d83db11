#pragma once

#include <functional>
#include <iosfwd>

namespace cellbench::cli {

/// Exit statuses of the cellbench CLI (sysexits.h values where one fits).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 2,       ///< bad command line
  kExitDataError = 65,  ///< EX_DATAERR: the input data is malformed or degenerate
  kExitSoftware = 70,   ///< EX_SOFTWARE: an internal error
};

/// What a command group needs while it registers itself: where to print, and the slot in which
/// the parsed subcommand leaves the action to run once parsing has succeeded.
struct CommandContext {
  std::ostream& out;
  std::ostream& err;
  std::function<int()> action;
};

}  // namespace cellbench::cli
