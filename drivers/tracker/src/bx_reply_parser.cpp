#include "cellbench/tracker/bx_reply_parser.hpp"

#include <stdexcept>
#include <string>

#include "cellbench/tracker/ascii_reply.hpp"
#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/reply_options.hpp"
#include "wire_format.hpp"

namespace cellbench::tracker {
namespace {

constexpr std::uint8_t kHandleValid = 0x01;
constexpr std::uint8_t kHandleMissing = 0x02;
constexpr std::uint8_t kHandleDisabled = 0x04;
constexpr std::uint8_t kStrayValid = 0x01;

class Reader {
 public:
  Reader(const unsigned char* begin, const unsigned char* end)
      : begin_(begin), p_(begin), end_(end) {}
  [[nodiscard]] bool has(std::size_t n) const { return static_cast<std::size_t>(end_ - p_) >= n; }
  [[nodiscard]] bool at_end() const { return p_ == end_; }
  [[nodiscard]] std::size_t offset() const { return static_cast<std::size_t>(p_ - begin_); }
  bool u8(std::uint8_t& v) {
    if (!has(1)) return false;
    v = *p_++;
    return true;
  }
  bool u16(std::uint16_t& v) {
    if (!has(2)) return false;
    v = wire::le16(p_);
    p_ += 2;
    return true;
  }
  bool u32(std::uint32_t& v) {
    if (!has(4)) return false;
    v = wire::le32(p_);
    p_ += 4;
    return true;
  }
  bool floats(double* out, int n) {
    if (!has(static_cast<std::size_t>(n) * 4)) return false;
    for (int i = 0; i < n; ++i, p_ += 4) out[i] = static_cast<double>(wire::lef32(p_));
    return true;
  }
  bool skip(std::size_t n) {
    if (!has(n)) return false;
    p_ += n;
    return true;
  }
  [[nodiscard]] const unsigned char* pos() const { return p_; }

 private:
  const unsigned char* begin_;
  const unsigned char* p_;
  const unsigned char* end_;
};

ReplyParseResult fail(const Reader& r, const char* what) {
  return {ReplyKind::kMalformed, 0, r.offset() + BxReplyParser::kHeaderSize, what};
}

// u8 count, ceil(n/8) bytes of out-of-volume bits (bit i of the list = byte i/8, bit i%8, LSB
// first), then n x 3 float32.
bool marker_block(Reader& r, std::vector<MarkerPosition>& out) {
  std::uint8_t n = 0;
  if (!r.u8(n)) return false;
  out.resize(n);
  const std::size_t oov_bytes = (static_cast<std::size_t>(n) + 7) / 8;
  if (!r.has(oov_bytes)) return false;
  const unsigned char* bits = r.pos();
  r.skip(oov_bytes);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].out_of_volume = ((bits[i / 8] >> (i % 8)) & 1U) != 0;
    out[i].has_position = true;
    if (!r.floats(out[i].p_mm.data(), 3)) return false;
  }
  return true;
}

}  // namespace

BxReplyParser::BxReplyParser(std::uint16_t options) : options_(options) {
  if ((options & reply_option::kTransforms) == 0) {
    throw std::invalid_argument("BX reply option 0x0001 (transforms) is required");
  }
  if ((options & ~reply_option::kSupported) != 0) {
    throw std::invalid_argument("unsupported BX reply option bits: " +
                                std::to_string(options & ~reply_option::kSupported));
  }
}

ReplyParseResult BxReplyParser::parse(std::string_view frame, TrackingReply& out) const {
  if (!frame.empty() && frame[0] != '\xC4') {
    // An ASCII frame is an answer to BX only as ERRORxx / WARNING; anything else (a late OKAY, a
    // CRC-valid garbage line) carries no reply, and kOk would hand the caller a stale `out`.
    const ReplyParseResult r = AsciiReply::check(frame).result;
    if (r.ok()) return {ReplyKind::kMalformed, 0, 0, "ASCII reply where a BX reply was expected"};
    return r;
  }
  const auto* data = reinterpret_cast<const unsigned char*>(frame.data());
  if (frame.size() < kOverhead + 1) return {ReplyKind::kMalformed, 0, 0, "BX reply too short"};
  if (data[1] != 0xA5) return {ReplyKind::kMalformed, 0, 1, "BX start sequence is not C4 A5"};
  const std::size_t body_size = wire::le16(data + 2);
  if (crc16(data, 4) != wire::le16(data + 4)) {
    return {ReplyKind::kBadCrc, 0, 4, "BX header CRC mismatch"};
  }
  if (frame.size() != body_size + kOverhead) {
    return {ReplyKind::kMalformed, 0, 2, "BX frame size differs from its header length"};
  }
  const unsigned char* body = data + kHeaderSize;
  if (crc16(body, body_size) != wire::le16(body + body_size)) {
    return {ReplyKind::kBadCrc, 0, kHeaderSize + body_size, "BX body CRC mismatch"};
  }
  Reader r(body, body + body_size);
  std::uint8_t count = 0;
  if (!r.u8(count)) return fail(r, "missing handle count");
  out.tools.resize(count);
  for (auto& t : out.tools) {
    std::uint8_t status = 0;
    if (!r.u8(t.handle) || !r.u8(status)) return fail(r, "handle record truncated");
    t.has_frame = false;
    t.has_single_stray = false;
    t.markers.clear();
    t.q_tracker_tool = {1.0, 0.0, 0.0, 0.0};
    t.p_tracker_tool_mm = {0.0, 0.0, 0.0};
    t.rms_mm = 0.0;
    t.port_status = 0;
    t.frame = 0;
    if ((status & kHandleDisabled) != 0) {
      t.status = ToolStatus::kDisabled;
      continue;
    }
    if ((status & kHandleValid) != 0) {
      t.status = ToolStatus::kValid;
    } else if ((status & kHandleMissing) != 0) {
      t.status = ToolStatus::kMissing;
    } else {
      return fail(r, "handle status is neither valid, missing nor disabled");
    }
    if (t.status == ToolStatus::kValid) {
      double v[8];
      if (!r.floats(v, 8)) return fail(r, "transform truncated");
      t.q_tracker_tool = {v[0], v[1], v[2], v[3]};
      t.p_tracker_tool_mm = {v[4], v[5], v[6]};
      t.rms_mm = v[7];
    }
    if (!r.u32(t.port_status) || !r.u32(t.frame)) return fail(r, "port status/frame truncated");
    t.has_frame = true;
    if ((options_ & reply_option::kToolInfo) != 0 && !r.skip(11)) {
      return fail(r, "tool info truncated");
    }
    if ((options_ & reply_option::kSingleStray) != 0) {
      std::uint8_t s = 0;
      if (!r.u8(s)) return fail(r, "single stray status truncated");
      if ((s & kStrayValid) != 0) {
        if (!r.floats(t.single_stray_mm.data(), 3)) return fail(r, "single stray truncated");
        t.has_single_stray = true;
      }
    }
    if ((options_ & reply_option::kMarkers) != 0 && !marker_block(r, t.markers)) {
      return fail(r, "tool marker block truncated");
    }
  }
  out.strays.clear();
  if ((options_ & reply_option::kPassiveStray) != 0 && !marker_block(r, out.strays)) {
    return fail(r, "passive stray block truncated");
  }
  if (!r.u16(out.system_status)) return fail(r, "system status truncated");
  if (!r.at_end()) return fail(r, "extra bytes after the system status");
  return {ReplyKind::kOk, 0, 0, ""};
}

}  // namespace cellbench::tracker
