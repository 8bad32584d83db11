#include "cellbench/tracker/tx_reply_parser.hpp"

#include <stdexcept>
#include <string>

#include "cellbench/tracker/ascii_reply.hpp"
#include "cellbench/tracker/reply_options.hpp"
#include "wire_format.hpp"

namespace cellbench::tracker {
namespace {

constexpr double kQuatScale = 10000.0;  // sign + 5 digits, implied /10000
constexpr double kPosScale = 100.0;     // sign + 6 digits, implied /100 mm

class Cursor {
 public:
  Cursor(const char* begin, const char* end) : begin_(begin), p_(begin), end_(end) {}
  [[nodiscard]] bool has(std::size_t n) const { return static_cast<std::size_t>(end_ - p_) >= n; }
  [[nodiscard]] char peek() const { return p_ < end_ ? *p_ : '\0'; }
  [[nodiscard]] bool at_end() const { return p_ == end_; }
  [[nodiscard]] std::size_t offset() const { return static_cast<std::size_t>(p_ - begin_); }
  bool literal(std::string_view s) {
    if (!has(s.size()) || std::string_view(p_, s.size()) != s) return false;
    p_ += s.size();
    return true;
  }
  bool hex(int n, std::uint32_t& v) {
    if (!has(static_cast<std::size_t>(n)) || !wire::hex(p_, n, v)) return false;
    p_ += n;
    return true;
  }
  template <int N>
  bool hex(std::uint32_t& v) {
    if (!has(N) || !wire::hex<N>(p_, v)) return false;
    p_ += N;
    return true;
  }
  template <int D>
  bool fixed(double scale, double& v) {
    std::int32_t i = 0;
    if (!has(D + 1) || !wire::signed_decimal<D>(p_, i)) return false;
    p_ += D + 1;
    v = static_cast<double>(i) / scale;
    return true;
  }
  bool xyz(std::array<double, 3>& p_mm) {
    return fixed<6>(kPosScale, p_mm[0]) && fixed<6>(kPosScale, p_mm[1]) &&
           fixed<6>(kPosScale, p_mm[2]);
  }
  /// The 51-character transform (4 quaternion, 3 position, 1 error fields), one bounds check and
  /// one validity branch for all eight fields.
  bool transform(ToolRecord& t) {
    if (!has(51)) return false;
    const char* p = p_;
    std::int32_t v[8];
    bool ok = false;
    if (has(54)) {  // the SWAR reads 8 bytes from each field's first digit
      ok = wire::signed_decimal_swar<5>(p, v[0]) & wire::signed_decimal_swar<5>(p + 6, v[1]) &
           wire::signed_decimal_swar<5>(p + 12, v[2]) & wire::signed_decimal_swar<5>(p + 18, v[3]) &
           wire::signed_decimal_swar<6>(p + 24, v[4]) & wire::signed_decimal_swar<6>(p + 31, v[5]) &
           wire::signed_decimal_swar<6>(p + 38, v[6]) & wire::signed_decimal_swar<5>(p + 45, v[7]);
    } else {
      ok = wire::signed_decimal<5>(p, v[0]) & wire::signed_decimal<5>(p + 6, v[1]) &
           wire::signed_decimal<5>(p + 12, v[2]) & wire::signed_decimal<5>(p + 18, v[3]) &
           wire::signed_decimal<6>(p + 24, v[4]) & wire::signed_decimal<6>(p + 31, v[5]) &
           wire::signed_decimal<6>(p + 38, v[6]) & wire::signed_decimal<5>(p + 45, v[7]);
    }
    if (!ok) return false;
    for (int k = 0; k < 4; ++k) t.q_tracker_tool[static_cast<std::size_t>(k)] = v[k] / kQuatScale;
    for (int k = 0; k < 3; ++k)
      t.p_tracker_tool_mm[static_cast<std::size_t>(k)] = v[4 + k] / kPosScale;
    t.rms_mm = v[7] / kQuatScale;
    p_ += 51;
    return true;
  }
  void skip(std::size_t n) { p_ += n; }

 private:
  const char* begin_;
  const char* p_;
  const char* end_;
};

ReplyParseResult fail(const Cursor& c, const char* what) {
  return {ReplyKind::kMalformed, 0, c.offset(), what};
}

// `<n 2hex><ceil(n/4) hex OOV bits, MSB first, padding at the front><positions>`; without 0x0800
// only in-volume markers carry a position (ndicapi comment, MITK).
bool marker_block(Cursor& c, bool all_reported, std::vector<MarkerPosition>& out) {
  std::uint32_t n = 0;
  if (!c.hex(2, n)) return false;
  out.resize(n);
  const int oov_chars = static_cast<int>((n + 3) / 4);
  const std::uint32_t padding = static_cast<std::uint32_t>(oov_chars) * 4 - n;
  std::uint32_t bit_index = 0;  // counts over the bitmap including padding
  for (int k = 0; k < oov_chars; ++k) {
    std::uint32_t nibble = 0;
    if (!c.hex(1, nibble)) return false;
    for (int b = 3; b >= 0; --b, ++bit_index) {
      if (bit_index < padding) continue;
      out[bit_index - padding].out_of_volume = ((nibble >> static_cast<unsigned>(b)) & 1U) != 0;
    }
  }
  for (auto& m : out) {
    m.has_position = all_reported || !m.out_of_volume;
    if (m.has_position) {
      if (!c.xyz(m.p_mm)) return false;
    } else {
      m.p_mm = {0.0, 0.0, 0.0};
    }
  }
  return true;
}

}  // namespace

TxReplyParser::TxReplyParser(std::uint16_t options) : options_(options) {
  if ((options & reply_option::kTransforms) == 0) {
    throw std::invalid_argument("TX reply option 0x0001 (transforms) is required");
  }
  if ((options & ~reply_option::kSupported) != 0) {
    throw std::invalid_argument("unsupported TX reply option bits: " +
                                std::to_string(options & ~reply_option::kSupported));
  }
}

ReplyParseResult TxReplyParser::parse(std::string_view frame, TrackingReply& out) const {
  const AsciiReply checked = AsciiReply::check(frame);
  if (!checked.result.ok()) return checked.result;
  const std::string_view payload = checked.payload;
  Cursor c(payload.data(), payload.data() + payload.size());
  const bool all_reported = (options_ & reply_option::kNotNormallyReported) != 0;

  std::uint32_t count = 0;
  if (!c.hex(2, count)) return fail(c, "handle count is not 2 hex digits");
  out.tools.resize(count);
  for (auto& t : out.tools) {
    std::uint32_t handle = 0;
    if (!c.hex<2>(handle)) return fail(c, "handle is not 2 hex digits");
    t.handle = static_cast<std::uint8_t>(handle);
    t.has_frame = true;
    t.has_single_stray = false;
    t.markers.clear();
    const char first = c.peek();
    if (first == '+' || first == '-') {
      t.status = ToolStatus::kValid;
      if (!c.transform(t)) {
        return fail(c, "transform is not 4 x (sign + 5), 3 x (sign + 6), 1 x (sign + 5) digits");
      }
    } else {
      t.q_tracker_tool = {1.0, 0.0, 0.0, 0.0};
      t.p_tracker_tool_mm = {0.0, 0.0, 0.0};
      t.rms_mm = 0.0;
      if (c.literal("MISSING")) {
        t.status = ToolStatus::kMissing;
      } else if (c.literal("DISABLED")) {
        t.status = ToolStatus::kDisabled;
      } else if (c.literal("UNOCCUPIED")) {
        t.status = ToolStatus::kUnoccupied;
        // Most parsers read port status + frame after UNOCCUPIED; ndicapi reads nothing. Accept
        // both.
        if (c.peek() == '\n') {
          t.has_frame = false;
          t.port_status = 0;
          t.frame = 0;
        }
      } else {
        return fail(c, "expected a transform, MISSING, DISABLED or UNOCCUPIED");
      }
    }
    if (t.has_frame) {
      if (!c.hex<8>(t.port_status)) return fail(c, "port status is not 8 hex digits");
      if (!c.hex<8>(t.frame)) return fail(c, "frame number is not 8 hex digits");
    }
    if (t.has_frame && (options_ & reply_option::kToolInfo) != 0) {
      if (!c.has(20)) return fail(c, "tool info shorter than 20 characters");
      c.skip(20);
    }
    if (t.has_frame && (options_ & reply_option::kSingleStray) != 0) {
      if (c.literal("MISSING") || c.literal("DISABLED")) {
        t.has_single_stray = false;
      } else if (c.xyz(t.single_stray_mm)) {
        t.has_single_stray = true;
      } else {
        return fail(c, "single stray is not 3 x (sign + 6 digits), MISSING or DISABLED");
      }
    }
    if (t.has_frame && (options_ & reply_option::kMarkers) != 0) {
      if (!marker_block(c, all_reported, t.markers)) return fail(c, "malformed tool marker block");
    }
    if (!c.literal("\n")) return fail(c, "handle record does not end with LF");
  }
  out.strays.clear();
  if ((options_ & reply_option::kPassiveStray) != 0) {
    if (!marker_block(c, all_reported, out.strays)) return fail(c, "malformed passive stray block");
    c.literal("\n");  // some firmware ends the stray block with LF; accept either
  }
  std::uint32_t sys = 0;
  if (!c.hex(4, sys)) return fail(c, "system status is not 4 hex digits");
  out.system_status = static_cast<std::uint16_t>(sys);
  if (!c.at_end()) return fail(c, "extra characters after the system status");
  return {ReplyKind::kOk, 0, 0, ""};
}

}  // namespace cellbench::tracker
