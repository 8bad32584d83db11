#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cellbench/tracker/reply_parse_result.hpp"
#include "cellbench/tracker/tracking_reply.hpp"

namespace cellbench::tracker {

/// Parses binary `BX:<options>` replies: `C4 A5`, u16le body length N, u16le header CRC, N body
/// bytes, u16le body CRC (both CRCs checked separately). An ASCII `ERRORxx<crc>\r` (what a tracker
/// sends when it refuses BX) is recognised too. Little-endian fields, float32 values, mm.
class BxReplyParser {
 public:
  static constexpr std::size_t kHeaderSize = 6;
  static constexpr std::size_t kOverhead = 8;  ///< header + body CRC

  /// See TxReplyParser: 0x0001 is required; unknown bits throw std::invalid_argument.
  explicit BxReplyParser(std::uint16_t options = 0x0001);

  ReplyParseResult parse(std::string_view frame, TrackingReply& out) const;

  [[nodiscard]] std::uint16_t options() const { return options_; }

 private:
  std::uint16_t options_;
};

}  // namespace cellbench::tracker
