#pragma once

#include <cstddef>
#include <cstdint>

namespace cellbench::tracker {

/// How a reply parse ended. Only kOk fills the output reply.
enum class ReplyKind : std::uint8_t {
  kOk,            ///< a tracking reply, parsed
  kBadCrc,        ///< well framed, CRC mismatch: nothing in it is trusted
  kMalformed,     ///< CRC matched (or could not be located) but the layout is wrong
  kDeviceError,   ///< `ERRORxx`: the device refused the command (see error_code)
  kDeviceWarning  ///< `WARNING[xx]`
};

struct ReplyParseResult {
  ReplyKind kind = ReplyKind::kMalformed;
  std::uint8_t error_code = 0;  ///< for kDeviceError / kDeviceWarning
  std::size_t offset = 0;       ///< for kMalformed: byte offset where parsing failed
  const char* what = "";        ///< for kMalformed: a short static description

  [[nodiscard]] bool ok() const { return kind == ReplyKind::kOk; }
};

}  // namespace cellbench::tracker
