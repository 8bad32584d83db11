#pragma once

#include <string_view>

#include "cellbench/tracker/reply_parse_result.hpp"

namespace cellbench::tracker {

/// An ASCII reply frame split into payload and checked CRC: `<payload><CRC 4 hex><CR>`.
struct AsciiReply {
  ReplyParseResult result;   ///< kOk for a data payload (incl. `OKAY`), else error/warning/bad
  std::string_view payload;  ///< the bytes covered by the CRC (valid while the frame is)

  /// Checks the terminator and the CRC, then recognises `ERRORxx` and `WARNING[xx]`.
  /// `frame` may end with or without the CR.
  static AsciiReply check(std::string_view frame) noexcept;
};

}  // namespace cellbench::tracker
