#include "cellbench/tracker/ascii_reply.hpp"

#include <cstdint>

#include "cellbench/tracker/crc16.hpp"
#include "wire_format.hpp"

namespace cellbench::tracker {

AsciiReply AsciiReply::check(std::string_view frame) noexcept {
  AsciiReply r;
  if (!frame.empty() && frame.back() == '\r') frame.remove_suffix(1);
  if (frame.size() < 4) {
    r.result = {ReplyKind::kMalformed, 0, frame.size(), "reply shorter than its CRC"};
    return r;
  }
  const std::size_t n = frame.size() - 4;
  std::uint32_t crc_sent = 0;
  if (!wire::hex(frame.data() + n, 4, crc_sent)) {
    r.result = {ReplyKind::kMalformed, 0, n, "CRC field is not 4 hex digits"};
    return r;
  }
  if (crc16(frame.data(), n) != crc_sent) {
    r.result = {ReplyKind::kBadCrc, 0, n, "CRC mismatch"};
    return r;
  }
  r.payload = frame.substr(0, n);
  const std::string_view p = r.payload;
  if (p.size() >= 5 && p.substr(0, 5) == "ERROR") {
    std::uint32_t code = 0;
    if (p.size() != 7 || !wire::hex(p.data() + 5, 2, code)) {
      r.result = {ReplyKind::kMalformed, 0, 5, "ERROR without a 2-hex code"};
      return r;
    }
    r.result = {ReplyKind::kDeviceError, static_cast<std::uint8_t>(code), 0, "device error"};
    return r;
  }
  if (p.size() >= 7 && p.substr(0, 7) == "WARNING") {
    std::uint32_t code = 0;
    if (p.size() == 9 && wire::hex(p.data() + 7, 2, code)) {
      r.result = {ReplyKind::kDeviceWarning, static_cast<std::uint8_t>(code), 0, "device warning"};
    } else if (p.size() == 7) {
      r.result = {ReplyKind::kDeviceWarning, 0, 0, "device warning"};
    } else {
      r.result = {ReplyKind::kMalformed, 0, 7, "WARNING with a malformed code"};
    }
    return r;
  }
  r.result = {ReplyKind::kOk, 0, 0, ""};
  return r;
}

}  // namespace cellbench::tracker
