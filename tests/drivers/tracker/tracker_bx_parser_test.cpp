// BX (binary) reply parsing on literal bytes and on replies built field by field.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "cellbench/tracker/bx_reply_parser.hpp"
#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/ndi_command.hpp"

namespace {

using cellbench::tracker::BxReplyParser;
using cellbench::tracker::crc16;
using cellbench::tracker::ReplyKind;
using cellbench::tracker::ToolStatus;
using cellbench::tracker::TrackingReply;

// One valid handle 0A: q (1,0,0,0), p (12.5, -56.75, -1500) mm, err 0.25, port status 0x31,
// frame 0xFFFFFFFE, system status 0x0040. Bytes (CRCs included) written out by hand from the
// layout.
const std::string kLiteral(
    "\xC4\xA5\x2D\x00\x30\x43\x01\x0A\x01\x00\x00\x80\x3F\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x48\x41\x00\x00\x63\xC2\x00\x80\xBB\xC4\x00\x00\x80\x3E\x31\x00\x00"
    "\x00\xFE\xFF\xFF\xFF\x40\x00\x9A\x15",
    53);

class Bx {
 public:
  Bx& u8(unsigned v) {
    body_ += static_cast<char>(v);
    return *this;
  }
  Bx& u16(unsigned v) { return u8(v & 0xFF).u8((v >> 8) & 0xFF); }
  Bx& u32(std::uint32_t v) { return u16(v & 0xFFFF).u16(v >> 16); }
  Bx& f32(float f) {
    std::uint32_t b = 0;
    std::memcpy(&b, &f, 4);
    return u32(b);
  }
  [[nodiscard]] std::string frame() const {
    std::string h("\xC4\xA5", 2);
    h += static_cast<char>(body_.size() & 0xFF);
    h += static_cast<char>(body_.size() >> 8);
    const std::uint16_t hc = crc16(h);
    h += static_cast<char>(hc & 0xFF);
    h += static_cast<char>(hc >> 8);
    const std::uint16_t bc = crc16(body_);
    return h + body_ + static_cast<char>(bc & 0xFF) + static_cast<char>(bc >> 8);
  }

 private:
  std::string body_;
};

TEST(TrackerBxParser, LiteralReply) {
  TrackingReply r;
  const auto res = BxReplyParser().parse(kLiteral, r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.tools.size(), 1U);
  const auto& t = r.tools[0];
  EXPECT_EQ(t.handle, 0x0A);
  EXPECT_EQ(t.status, ToolStatus::kValid);
  EXPECT_DOUBLE_EQ(t.q_tracker_tool[0], 1.0);
  EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[0], 12.5);
  EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[1], -56.75);
  EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[2], -1500.0);
  EXPECT_DOUBLE_EQ(t.rms_mm, 0.25);
  EXPECT_EQ(t.port_status, 0x31U);
  EXPECT_EQ(t.frame, 0xFFFFFFFEU);
  EXPECT_EQ(r.system_status, 0x0040);
}

TEST(TrackerBxParser, HeaderCrcMatchesReferenceResidueRule) {
  // Running the CRC over header + header CRC restarts at zero (CRC-16/ARC residue).
  EXPECT_EQ(crc16(kLiteral.substr(0, 6)), 0);
  EXPECT_EQ(crc16(kLiteral.substr(6)), 0);
}

TEST(TrackerBxParser, MissingAndDisabledHandles) {
  Bx b;
  b.u8(3);
  b.u8(0x0A).u8(0x02).u32(0x31).u32(7);  // missing: port status + frame, no transform
  b.u8(0x0B).u8(0x04);                   // disabled: nothing more
  b.u8(0x0C).u8(0x01);
  for (float f : {0.7071F, 0.0F, 0.7071F, 0.0F, 1.0F, 2.0F, 3.0F, 0.05F}) b.f32(f);
  b.u32(0x31).u32(7);
  b.u16(0x0000);
  TrackingReply r;
  const auto res = BxReplyParser().parse(b.frame(), r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.tools.size(), 3U);
  EXPECT_EQ(r.tools[0].status, ToolStatus::kMissing);
  EXPECT_EQ(r.tools[0].frame, 7U);
  EXPECT_EQ(r.tools[1].status, ToolStatus::kDisabled);
  EXPECT_FALSE(r.tools[1].has_frame);
  EXPECT_EQ(r.tools[2].status, ToolStatus::kValid);
  EXPECT_FLOAT_EQ(static_cast<float>(r.tools[2].q_tracker_tool[0]), 0.7071F);
  EXPECT_DOUBLE_EQ(r.tools[2].p_tracker_tool_mm[2], 3.0);
}

TEST(TrackerBxParser, StraysWithOutOfVolumeBits) {
  Bx b;
  b.u8(0);                    // no handles
  b.u8(9).u8(0x05).u8(0x01);  // 9 strays: bits 0, 2 and 8 out of volume
  for (int i = 0; i < 9; ++i) b.f32(static_cast<float>(i)).f32(0.5F).f32(-1.0F);
  b.u16(0x0002);
  TrackingReply r;
  const auto res = BxReplyParser(0x1001).parse(b.frame(), r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.strays.size(), 9U);
  EXPECT_TRUE(r.strays[0].out_of_volume);
  EXPECT_FALSE(r.strays[1].out_of_volume);
  EXPECT_TRUE(r.strays[2].out_of_volume);
  EXPECT_TRUE(r.strays[8].out_of_volume);
  EXPECT_DOUBLE_EQ(r.strays[8].p_mm[0], 8.0);
  EXPECT_EQ(r.system_status, 0x0002);
}

TEST(TrackerBxParser, SingleStrayToolInfoAndMarkers) {
  Bx b;
  b.u8(1).u8(0x0A).u8(0x01);
  for (int i = 0; i < 8; ++i) b.f32(0.0F);
  b.u32(0x31).u32(99);
  for (int i = 0; i < 11; ++i) b.u8(0xEE);                     // 0x0002
  b.u8(0x01).f32(1.0F).f32(2.0F).f32(3.0F);                    // 0x0004
  b.u8(2).u8(0x02).f32(1).f32(1).f32(1).f32(2).f32(2).f32(2);  // 0x0008
  b.u16(0);
  TrackingReply r;
  const auto res = BxReplyParser(0x000F).parse(b.frame(), r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  EXPECT_TRUE(r.tools[0].has_single_stray);
  EXPECT_DOUBLE_EQ(r.tools[0].single_stray_mm[2], 3.0);
  ASSERT_EQ(r.tools[0].markers.size(), 2U);
  EXPECT_FALSE(r.tools[0].markers[0].out_of_volume);
  EXPECT_TRUE(r.tools[0].markers[1].out_of_volume);
}

TEST(TrackerBxParser, CorruptionIsDetected) {
  TrackingReply r;
  const BxReplyParser p;
  std::string body_flip = kLiteral;
  body_flip[20] = static_cast<char>(body_flip[20] ^ 0x01);
  EXPECT_EQ(p.parse(body_flip, r).kind, ReplyKind::kBadCrc);
  std::string crc_flip = kLiteral;
  crc_flip.back() = static_cast<char>(crc_flip.back() ^ 0x80);
  EXPECT_EQ(p.parse(crc_flip, r).kind, ReplyKind::kBadCrc);
  std::string header_flip = kLiteral;
  header_flip[2] = 0x2E;  // length changed, header CRC no longer matches
  EXPECT_EQ(p.parse(header_flip, r).kind, ReplyKind::kBadCrc);
  EXPECT_EQ(p.parse(kLiteral.substr(0, 30), r).kind, ReplyKind::kMalformed);  // truncated
  std::string bad_start = kLiteral;
  bad_start[1] = 0x55;
  EXPECT_EQ(p.parse(bad_start, r).kind, ReplyKind::kMalformed);
  EXPECT_EQ(p.parse(kLiteral + "x", r).kind, ReplyKind::kMalformed);  // surplus byte
}

TEST(TrackerBxParser, BodyLayoutErrorsWithGoodCrc) {
  TrackingReply r;
  Bx truncated;
  truncated.u8(1).u8(0x0A).u8(0x01).f32(1.0F);  // transform cut short
  EXPECT_EQ(BxReplyParser().parse(truncated.frame(), r).kind, ReplyKind::kMalformed);
  Bx bad_status;
  bad_status.u8(1).u8(0x0A).u8(0x00).u16(0);
  EXPECT_EQ(BxReplyParser().parse(bad_status.frame(), r).kind, ReplyKind::kMalformed);
  Bx extra;
  extra.u8(0).u16(0).u8(0xFF);
  EXPECT_EQ(BxReplyParser().parse(extra.frame(), r).kind, ReplyKind::kMalformed);
}

TEST(TrackerBxParser, AsciiErrorReplyToBx) {
  TrackingReply r;
  const auto res = BxReplyParser().parse(cellbench::tracker::format_ndi_reply("ERROR01"), r);
  EXPECT_EQ(res.kind, ReplyKind::kDeviceError);
  EXPECT_EQ(res.error_code, 0x01);
}

// Found by tests/fuzz/fuzz_bx_reply: a CRC-valid ASCII frame that is not ERROR/WARNING (here a NUL
// before "ERROR01", which leaves the CRC unchanged) parsed as kOk without touching the reply, so
// NdiSession would have counted the previous poll's reply again.
TEST(TrackerBxParser, AsciiDataReplyIsNotATrackingReply) {
  TrackingReply r;
  r.tools.resize(3);
  const std::string fuzz_input("\0ERROR016BC2\r", 13);
  for (const std::string& frame : {fuzz_input, cellbench::tracker::format_ndi_reply("OKAY")}) {
    const auto res = BxReplyParser().parse(frame, r);
    EXPECT_EQ(res.kind, ReplyKind::kMalformed) << res.what;
  }
  EXPECT_EQ(cellbench::tracker::format_ndi_reply(std::string("\0ERROR01", 8)), fuzz_input);
}

}  // namespace
