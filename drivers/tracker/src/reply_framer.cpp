#include "cellbench/tracker/reply_framer.hpp"

#include <cstring>

#include "cellbench/tracker/crc16.hpp"
#include "wire_format.hpp"

namespace cellbench::tracker {

ReplyFramer::ReplyFramer(std::size_t max_frame_bytes) : max_frame_bytes_(max_frame_bytes) {}

void ReplyFramer::compact() {
  if (start_ == 0) return;
  if (start_ == buf_.size()) {
    buf_.clear();
  } else {
    buf_.erase(0, start_);
  }
  start_ = 0;
}

void ReplyFramer::append(std::string_view bytes) {
  compact();
  buf_.append(bytes);
}

std::size_t ReplyFramer::clear() {
  const std::size_t n = buffered();
  buf_.clear();
  start_ = 0;
  return n;
}

std::optional<ReplyFrame> ReplyFramer::next() {
  const std::size_t avail = buffered();
  if (avail == 0) return std::nullopt;
  const char* p = buf_.data() + start_;
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  if (u[0] == 0xC4) {
    if (avail < 2) return std::nullopt;
    if (u[1] == 0xA5) {
      if (avail < 6) return std::nullopt;
      if (crc16(p, 4) != wire::le16(u + 4)) {
        start_ += 6;
        return ReplyFrame{ReplyFrame::Kind::kBinary, std::string_view(p, 6)};
      }
      const std::size_t total = static_cast<std::size_t>(wire::le16(u + 2)) + 8;
      if (avail < total) return std::nullopt;
      start_ += total;
      return ReplyFrame{ReplyFrame::Kind::kBinary, std::string_view(p, total)};
    }
  }
  const void* cr = std::memchr(p, '\r', avail);
  if (cr == nullptr) {
    if (avail > max_frame_bytes_) overflow_bytes_ += clear();
    return std::nullopt;
  }
  const std::size_t len = static_cast<std::size_t>(static_cast<const char*>(cr) - p) + 1;
  start_ += len;
  return ReplyFrame{ReplyFrame::Kind::kAscii, std::string_view(p, len)};
}

}  // namespace cellbench::tracker
