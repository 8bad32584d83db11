// TX (ASCII) reply parsing on literal replies: every layout edge case of the reference.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "cellbench/tracker/ndi_command.hpp"
#include "cellbench/tracker/reply_options.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"

namespace {

using cellbench::tracker::format_ndi_reply;
using cellbench::tracker::ReplyKind;
using cellbench::tracker::ToolStatus;
using cellbench::tracker::TrackingReply;
using cellbench::tracker::TxReplyParser;

// The worked example of the reference, CRC included: 0A visible, 0B missing.
const std::string kWorked =
    "020A+10000+00000+00000+00000+001234-005678-150000+01234000000310000ABCD\n"
    "0BMISSING000000310000ABCE\n00001D7D\r";

TEST(TrackerTxParser, WorkedExampleFromTheReference) {
  TrackingReply r;
  const auto res = TxReplyParser(0x0001).parse(kWorked, r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.tools.size(), 2U);
  const auto& a = r.tools[0];
  EXPECT_EQ(a.handle, 0x0A);
  EXPECT_EQ(a.status, ToolStatus::kValid);
  EXPECT_DOUBLE_EQ(a.q_tracker_tool[0], 1.0);
  EXPECT_DOUBLE_EQ(a.q_tracker_tool[1], 0.0);
  EXPECT_DOUBLE_EQ(a.p_tracker_tool_mm[0], 12.34);
  EXPECT_DOUBLE_EQ(a.p_tracker_tool_mm[1], -56.78);
  EXPECT_DOUBLE_EQ(a.p_tracker_tool_mm[2], -1500.00);
  EXPECT_DOUBLE_EQ(a.rms_mm, 0.1234);
  EXPECT_EQ(a.port_status, 0x31U);
  EXPECT_EQ(a.frame, 0xABCDU);
  const auto& b = r.tools[1];
  EXPECT_EQ(b.handle, 0x0B);
  EXPECT_EQ(b.status, ToolStatus::kMissing);
  EXPECT_EQ(b.port_status, 0x31U);
  EXPECT_EQ(b.frame, 0xABCEU);
  EXPECT_TRUE(b.has_frame);
  EXPECT_EQ(r.system_status, 0);
  EXPECT_TRUE(r.strays.empty());
}

TEST(TrackerTxParser, FrameWithoutTrailingCrIsAccepted) {
  TrackingReply r;
  EXPECT_TRUE(TxReplyParser().parse(kWorked.substr(0, kWorked.size() - 1), r).ok());
}

TEST(TrackerTxParser, NonUnitQuaternionNegativeValuesAndUnsignedFrame) {
  // Rounded quaternion (0.7071, 0, 0.7070, 0) is not unit; frame FFFFFF82 = 4294967170 unsigned
  // (the sign-extension bug of PLUS PR #244 would give a negative number).
  const std::string reply = format_ndi_reply(
      "0101+07071-00000+07070-00001-999999+000001-000000-0001000000031FFFFFF82\n0041");
  TrackingReply r;
  const auto res = TxReplyParser().parse(reply, r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  const auto& t = r.tools.at(0);
  EXPECT_DOUBLE_EQ(t.q_tracker_tool[0], 0.7071);
  EXPECT_DOUBLE_EQ(t.q_tracker_tool[2], 0.7070);
  EXPECT_DOUBLE_EQ(t.q_tracker_tool[3], -0.0001);
  EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[0], -9999.99);
  EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[1], 0.01);
  EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[2], 0.0);
  EXPECT_DOUBLE_EQ(t.rms_mm, -0.001);
  EXPECT_EQ(t.frame, 4294967170U);
  EXPECT_EQ(r.system_status, 0x0041);
}

TEST(TrackerTxParser, DisabledAndUnoccupiedRecords) {
  // UNOCCUPIED as most parsers read it (port status + frame), and as ndicapi reads it (nothing).
  const std::string reply = format_ndi_reply(
      "030ADISABLED0000001100000010\n0BUNOCCUPIED0000000000000011\n0CUNOCCUPIED\n0080");
  TrackingReply r;
  const auto res = TxReplyParser().parse(reply, r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.tools.size(), 3U);
  EXPECT_EQ(r.tools[0].status, ToolStatus::kDisabled);
  EXPECT_EQ(r.tools[0].frame, 0x10U);
  EXPECT_EQ(r.tools[1].status, ToolStatus::kUnoccupied);
  EXPECT_TRUE(r.tools[1].has_frame);
  EXPECT_EQ(r.tools[1].frame, 0x11U);
  EXPECT_EQ(r.tools[2].status, ToolStatus::kUnoccupied);
  EXPECT_FALSE(r.tools[2].has_frame);
  EXPECT_EQ(r.system_status, 0x0080);
}

TEST(TrackerTxParser, ZeroHandles) {
  TrackingReply r;
  r.tools.resize(3);  // stale content from an earlier reply must go
  ASSERT_TRUE(TxReplyParser().parse(format_ndi_reply("000000"), r).ok());
  EXPECT_TRUE(r.tools.empty());
}

TEST(TrackerTxParser, FieldReplyOneMissingHandle) {
  TrackingReply r;
  ASSERT_TRUE(TxReplyParser().parse(format_ndi_reply("0101MISSING0000003100000005\n0000"), r).ok());
  EXPECT_EQ(r.tools.at(0).handle, 0x01);
  EXPECT_EQ(r.tools.at(0).status, ToolStatus::kMissing);
}

TEST(TrackerTxParser, LowerCaseCrcIsAccepted) {
  std::string reply = kWorked;
  reply.replace(reply.size() - 5, 4, "1d7d");
  TrackingReply r;
  EXPECT_TRUE(TxReplyParser().parse(reply, r).ok());
}

TEST(TrackerTxParser, FlippedPayloadByteIsBadCrc) {
  std::string reply = kWorked;
  reply[35] = reply[35] == '1' ? '2' : '1';  // one digit of the position
  TrackingReply r;
  EXPECT_EQ(TxReplyParser().parse(reply, r).kind, ReplyKind::kBadCrc);
}

TEST(TrackerTxParser, FlippedCrcDigitIsBadCrc) {
  std::string reply = kWorked;
  reply[reply.size() - 2] = 'E';
  TrackingReply r;
  EXPECT_EQ(TxReplyParser().parse(reply, r).kind, ReplyKind::kBadCrc);
}

TEST(TrackerTxParser, TruncatedReplyIsRejected) {
  TrackingReply r;
  // Cut in the middle: the last 4 characters are no longer the CRC of the rest.
  const std::string cut = kWorked.substr(0, 40) + "\r";
  EXPECT_NE(TxReplyParser().parse(cut, r).kind, ReplyKind::kOk);
  // Truncated but re-CRCed (a firmware bug): caught by the layout check, with the offset.
  const auto res = TxReplyParser().parse(format_ndi_reply(kWorked.substr(0, 60)), r);
  EXPECT_EQ(res.kind, ReplyKind::kMalformed);
  EXPECT_GT(res.offset, 0U);
  // Shorter than a CRC.
  EXPECT_EQ(TxReplyParser().parse("AB\r", r).kind, ReplyKind::kMalformed);
  EXPECT_EQ(TxReplyParser().parse("", r).kind, ReplyKind::kMalformed);
}

TEST(TrackerTxParser, MalformedFieldsNameTheirOffset) {
  TrackingReply r;
  const TxReplyParser p;
  struct Case {
    const char* payload;
    std::size_t offset;
  };
  const Case cases[] = {
      {"0G", 0},                                                               // count not hex
      {"010A*10000+00000+00000+00000+001234-005678-150000+0123400000031", 4},  // bad sign
      {"010A+1000x+00000+00000+00000+001234-005678-150000+01234000000310000ABCD\n0000", 4},
      {"010A+10000+00000+00000+00000+001234-005678-150000+01234000000310000ABCD0000", 71},  // no LF
      {"010AMISSED000000310000ABCE\n0000", 4},      // unknown keyword
      {"020AMISSING000000310000ABCE\n0000", 30},    // fewer records than count
      {"010AMISSING000000310000ABCE\n0000FF", 32},  // trailing bytes
      {"010AMISSING00000Z310000ABCE\n0000", 11},    // port status not hex
  };
  for (const auto& c : cases) {
    const auto res = p.parse(format_ndi_reply(c.payload), r);
    EXPECT_EQ(res.kind, ReplyKind::kMalformed) << c.payload;
    EXPECT_EQ(res.offset, c.offset) << c.payload << ": " << res.what;
  }
}

TEST(TrackerTxParser, ErrorAndWarningReplies) {
  TrackingReply r;
  const TxReplyParser p;
  auto res = p.parse(format_ndi_reply("ERROR04"), r);
  EXPECT_EQ(res.kind, ReplyKind::kDeviceError);
  EXPECT_EQ(res.error_code, 0x04);
  res = p.parse(format_ndi_reply("ERROR0C"), r);
  EXPECT_EQ(res.error_code, 0x0C);
  res = p.parse("WARNING7423\r", r);
  EXPECT_EQ(res.kind, ReplyKind::kDeviceWarning);
  res = p.parse(format_ndi_reply("WARNING02"), r);
  EXPECT_EQ(res.kind, ReplyKind::kDeviceWarning);
  EXPECT_EQ(res.error_code, 0x02);
  // An ERROR with a broken CRC is a bad CRC, not an error code to trust.
  std::string bad = format_ndi_reply("ERROR04");
  bad[6] = '5';
  EXPECT_EQ(p.parse(bad, r).kind, ReplyKind::kBadCrc);
  EXPECT_EQ(p.parse(format_ndi_reply("ERRORZZ"), r).kind, ReplyKind::kMalformed);
}

TEST(TrackerTxParser, PassiveStraysWithoutNotNormallyReported) {
  // 5 strays, OOV bitmap "09" = 0000 1001: 3 padding bits, then markers 0..4 = 0,1,0,0,1.
  // Without 0x0800 only the 3 in-volume markers carry positions.
  const std::string reply = format_ndi_reply(
      "00"
      "0509"
      "+000100+000200+000300"
      "-000100-000200-000300"
      "+123456+000000-000001"
      "0000");
  TrackingReply r;
  const auto res = TxReplyParser(0x1001).parse(reply, r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.strays.size(), 5U);
  EXPECT_FALSE(r.strays[0].out_of_volume);
  EXPECT_TRUE(r.strays[1].out_of_volume);
  EXPECT_FALSE(r.strays[1].has_position);
  EXPECT_TRUE(r.strays[4].out_of_volume);
  EXPECT_FALSE(r.strays[4].has_position);
  EXPECT_DOUBLE_EQ(r.strays[0].p_mm[2], 3.0);
  EXPECT_DOUBLE_EQ(r.strays[2].p_mm[0], -1.0);
  EXPECT_DOUBLE_EQ(r.strays[3].p_mm[0], 1234.56);
  EXPECT_DOUBLE_EQ(r.strays[3].p_mm[2], -0.01);
}

TEST(TrackerTxParser, PassiveStraysWithNotNormallyReported) {
  // 2 strays: one bitmap hex char "1" = 0001, 2 padding bits, then markers 0, 1.
  const std::string payload =
      "00"
      "02"
      "1"
      "+000100+000200+000300"
      "-000100-000200-000300"
      "\n"
      "0000";
  TrackingReply r;
  const auto res = TxReplyParser(0x1801).parse(format_ndi_reply(payload), r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.strays.size(), 2U);
  EXPECT_FALSE(r.strays[0].out_of_volume);
  EXPECT_TRUE(r.strays[1].out_of_volume);  // bitmap 0001: 2 padding bits, then 0, 1
  EXPECT_TRUE(r.strays[1].has_position);
  EXPECT_DOUBLE_EQ(r.strays[1].p_mm[1], -2.0);
  // The same reply parsed without 0x0800 expects one position only, so it is malformed.
  EXPECT_EQ(TxReplyParser(0x1001).parse(format_ndi_reply(payload), r).kind, ReplyKind::kMalformed);
}

TEST(TrackerTxParser, OutOfVolumeToolReportedWithNotNormallyReported) {
  TrackingReply r;
  const auto res = TxReplyParser(0x0801).parse(
      format_ndi_reply(
          "010A+10000+00000+00000+00000+300000+000000-250000+00100000000710000000A\n0000"),
      r);
  ASSERT_TRUE(res.ok()) << res.what;
  EXPECT_EQ(r.tools[0].status, ToolStatus::kValid);
  EXPECT_EQ(r.tools[0].port_status & cellbench::tracker::port_status::kOutOfVolume, 0x40U);
}

TEST(TrackerTxParser, SingleStrayAndToolInfoOptions) {
  const std::string payload =
      "02"
      "0A+10000+00000+00000+00000+000100+000200+000300+0001000000031000000AA"
      "0123456789ABCDEF0123"     // 0x0002: 20 chars tool/marker info
      "+001000-002000+003000\n"  // 0x0004: single stray position
      "0BMISSING00000031000000AA"
      "0123456789ABCDEF0123"
      "MISSING\n"
      "0000";
  TrackingReply r;
  const auto res = TxReplyParser(0x0007).parse(format_ndi_reply(payload), r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  EXPECT_TRUE(r.tools[0].has_single_stray);
  EXPECT_DOUBLE_EQ(r.tools[0].single_stray_mm[1], -20.0);
  EXPECT_FALSE(r.tools[1].has_single_stray);
}

TEST(TrackerTxParser, ToolMarkerPositionsOption) {
  const std::string payload =
      "010A+10000+00000+00000+00000+000100+000200+000300+0001000000031000000AA"
      "03"
      "0"
      "+000100+000200+000300"
      "+000400+000500+000600"
      "+000700+000800+000900\n"
      "0000";
  TrackingReply r;
  const auto res = TxReplyParser(0x0009).parse(format_ndi_reply(payload), r);
  ASSERT_TRUE(res.ok()) << res.what << " at " << res.offset;
  ASSERT_EQ(r.tools[0].markers.size(), 3U);
  EXPECT_DOUBLE_EQ(r.tools[0].markers[2].p_mm[2], 9.0);
}

// Seeded random replies: every field value comes back exactly; any non-digit in a transform
// field (with the CRC fixed up, so only the layout check can catch it) is rejected.
TEST(TrackerTxParser, RandomRepliesRoundTripAndCorruptDigitsAreRejected) {
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> q(-99999, 99999);
  std::uniform_int_distribution<int> pos(-999999, 999999);
  const TxReplyParser parser;
  TrackingReply r;
  for (int it = 0; it < 2000; ++it) {
    int v[8] = {q(rng), q(rng), q(rng), q(rng), pos(rng), pos(rng), pos(rng), q(rng)};
    std::string p = "010A";
    char b[16];
    for (int k = 0; k < 8; ++k) {
      std::snprintf(b, sizeof b, "%c%0*d", v[k] < 0 ? '-' : '+', (k >= 4 && k < 7) ? 6 : 5,
                    v[k] < 0 ? -v[k] : v[k]);
      p += b;
    }
    p += "0000003100000001\n0000";
    ASSERT_TRUE(parser.parse(format_ndi_reply(p), r).ok()) << p;
    const auto& t = r.tools[0];
    for (int k = 0; k < 4; ++k) ASSERT_EQ(t.q_tracker_tool[k], v[k] / 10000.0) << p;
    for (int k = 0; k < 3; ++k) ASSERT_EQ(t.p_tracker_tool_mm[k], v[4 + k] / 100.0) << p;
    ASSERT_EQ(t.rms_mm, v[7] / 10000.0);
    // Corrupt one character of the transform (not a sign) into a non-digit.
    std::string bad = p;
    std::size_t at = 0;
    do {
      at = 4 + rng() % 51;
    } while (bad[at] == '+' || bad[at] == '-');
    const char junk[] = {'/', ':', ' ', 'A', '\0', '\x80', '+'};
    bad[at] = junk[rng() % sizeof junk];
    ASSERT_EQ(parser.parse(format_ndi_reply(bad), r).kind, ReplyKind::kMalformed) << bad;
  }
}

TEST(TrackerTxParser, OptionValidation) {
  EXPECT_THROW(TxReplyParser(0x0000), std::invalid_argument);
  EXPECT_THROW(TxReplyParser(0x0001 | 0x8000), std::invalid_argument);
  EXPECT_NO_THROW(TxReplyParser(0x1801));
}

}  // namespace
