#pragma once

#include <cstdint>
#include <string_view>

#include "cellbench/tracker/reply_parse_result.hpp"
#include "cellbench/tracker/tracking_reply.hpp"

namespace cellbench::tracker {

/// Parses ASCII `TX:<options>` replies (NDI Combined API, see docs/tracker.md for the layout).
///
/// Hand-written on purpose: the layout is fixed-width, so one forward pass reads each field in
/// place (no copies, no sscanf, no allocation once `out` has grown), after one table-driven CRC
/// sweep. Every length is bounds-checked; any deviation is kMalformed with the byte offset.
class TxReplyParser {
 public:
  /// `options` are the TX reply options the command asked for; 0x0001 is required. Throws
  /// std::invalid_argument for bits this parser does not know.
  explicit TxReplyParser(std::uint16_t options = 0x0001);

  /// Parses one reply frame (with or without its trailing CR). On kOk `out` holds the reply;
  /// otherwise `out` is unspecified and must not be used.
  ReplyParseResult parse(std::string_view frame, TrackingReply& out) const;

  [[nodiscard]] std::uint16_t options() const { return options_; }

 private:
  std::uint16_t options_;
};

}  // namespace cellbench::tracker
