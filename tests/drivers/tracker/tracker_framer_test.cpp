#include <gtest/gtest.h>

#include <string>

#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/ndi_command.hpp"
#include "cellbench/tracker/reply_framer.hpp"

namespace {

using cellbench::tracker::format_ndi_reply;
using cellbench::tracker::ReplyFrame;
using cellbench::tracker::ReplyFramer;

const std::string kBinary(
    "\xC4\xA5\x2D\x00\x30\x43\x01\x0A\x01\x00\x00\x80\x3F\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x48\x41\x00\x00\x63\xC2\x00\x80\xBB\xC4\x00\x00\x80\x3E\x31\x00\x00"
    "\x00\xFE\xFF\xFF\xFF\x40\x00\x9A\x15",
    53);

TEST(TrackerFramer, AsciiByCrKeepingSurplus) {
  ReplyFramer f;
  f.append("OKAYA896\rOKA");
  auto fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->kind, ReplyFrame::Kind::kAscii);
  EXPECT_EQ(fr->bytes, "OKAYA896\r");
  EXPECT_FALSE(f.next());
  EXPECT_EQ(f.buffered(), 3U);
  f.append("YA896\r");
  fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->bytes, "OKAYA896\r");
  EXPECT_EQ(f.buffered(), 0U);
}

TEST(TrackerFramer, MultiRecordAsciiEndsOnlyAtCr) {
  ReplyFramer f;
  const std::string reply =
      format_ndi_reply("020AMISSING0000003100000001\n0BMISSING0000003100000001\n0000");
  f.append(reply);
  auto fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->bytes, reply);
}

TEST(TrackerFramer, BinaryByHeaderLengthEvenWithCrInside) {
  // The binary body contains no CR here, but a CR byte (0x0D) inside must not end the frame.
  std::string with_cr = kBinary;
  ReplyFramer f;
  f.append(with_cr.substr(0, 5));
  EXPECT_FALSE(f.next());  // header incomplete
  f.append(with_cr.substr(5, 20));
  EXPECT_FALSE(f.next());  // body incomplete
  f.append(with_cr.substr(25) + "OKAYA896\r");
  auto fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->kind, ReplyFrame::Kind::kBinary);
  EXPECT_EQ(fr->bytes, kBinary);
  fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->bytes, "OKAYA896\r");
}

TEST(TrackerFramer, BinaryFrameContainingCrByte) {
  // Length 0x0D00? No: a length byte of 0x0D (13) puts a CR right in the header.
  std::string h("\xC4\xA5\x0D\x00", 4);
  const std::uint16_t hc = cellbench::tracker::crc16(h);
  h += static_cast<char>(hc & 0xFF);
  h += static_cast<char>(hc >> 8);
  const std::string frame = h + std::string(13, '\r') + "xx";
  ReplyFramer f;
  f.append(frame);
  auto fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->kind, ReplyFrame::Kind::kBinary);
  EXPECT_EQ(fr->bytes.size(), 21U);
}

TEST(TrackerFramer, BadBinaryHeaderYieldsOnlyTheHeader) {
  std::string bad = kBinary;
  bad[3] = 0x7F;  // absurd length; header CRC fails
  ReplyFramer f;
  f.append(bad);
  auto fr = f.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->bytes.size(), 6U);
  EXPECT_EQ(f.buffered(), bad.size() - 6);
}

TEST(TrackerFramer, GarbageWithoutCrIsDroppedAndCounted) {
  ReplyFramer f(16);
  f.append(std::string(10, 'x'));
  EXPECT_FALSE(f.next());
  f.append(std::string(10, 'y'));
  EXPECT_FALSE(f.next());
  EXPECT_EQ(f.overflow_bytes(), 20U);
  EXPECT_EQ(f.buffered(), 0U);
  EXPECT_EQ(f.clear(), 0U);
}

}  // namespace
