#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace cellbench::tracker {

/// One reply cut out of the byte stream.
struct ReplyFrame {
  enum class Kind : std::uint8_t { kAscii, kBinary };
  Kind kind = Kind::kAscii;
  std::string_view bytes;  ///< the whole frame (ASCII incl. its CR); valid until the next call
};

/// Cuts NDI replies out of a byte stream: a frame starting `C4 A5` is binary and ends after
/// u16le(length) + 8 bytes; anything else is ASCII and ends at the first CR. Bytes after a frame
/// stay buffered for the next one (a TCP read may carry several replies or a partial one).
///
/// A binary header whose CRC fails yields just the 6 header bytes (its length is not trusted);
/// an ASCII run longer than `max_frame_bytes` without a CR is dropped and counted as garbage.
class ReplyFramer {
 public:
  explicit ReplyFramer(std::size_t max_frame_bytes = 65536 + 8);

  void append(std::string_view bytes);
  /// The next complete frame, or nullopt if more bytes are needed.
  std::optional<ReplyFrame> next();
  /// Drops every buffered byte; returns how many were dropped.
  std::size_t clear();

  [[nodiscard]] std::size_t buffered() const { return buf_.size() - start_; }
  [[nodiscard]] std::uint64_t overflow_bytes() const { return overflow_bytes_; }

 private:
  void compact();

  std::size_t max_frame_bytes_;
  std::string buf_;
  std::size_t start_ = 0;
  std::uint64_t overflow_bytes_ = 0;
};

}  // namespace cellbench::tracker
