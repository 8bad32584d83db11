#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/ndi_command.hpp"

namespace {

using cellbench::tracker::crc16;
using cellbench::tracker::crc16_bitwise;

struct Vector {
  const char* text;
  std::uint16_t crc;
};

// Vectors from the reference (consistent with the literals in ndicapi).
constexpr Vector kVectors[] = {
    {"123456789", 0xBB3D},  // CRC-16/ARC check value
    {"INIT:", 0xE3A5},
    {"OKAY", 0xA896},
    {"RESET", 0xBE6F},
    {"VER:0", 0x65EE},
    {"GETINFO:Features.Firmware.Version", 0x0492},
    {"TSTART:", 0x5423},
    {"TSTOP:", 0x2C14},
    {"TX:0801", 0xC19B},
    {"BX:0801", 0x00EC},
    {"PHSR:00", 0x20FF},
    {"COMM:50000", 0x0048},
    {"TX:0001", 0x031A},
    {"030A0010B0010C001", 0xC254},  // field PHSR reply
    {"1", 0xD4C1},                  // field BEEP reply
    {"WARNING", 0x7423},            // MITK's fixed WARNING7423
};

TEST(TrackerCrc16, ReferenceVectorsTableDriven) {
  for (const auto& v : kVectors) EXPECT_EQ(crc16(v.text), v.crc) << v.text;
}

TEST(TrackerCrc16, ReferenceVectorsBitwise) {
  for (const auto& v : kVectors) {
    const std::string s(v.text);
    EXPECT_EQ(crc16_bitwise(s.data(), s.size()), v.crc) << v.text;
  }
}

TEST(TrackerCrc16, EmptyIsZero) { EXPECT_EQ(crc16(""), 0); }

TEST(TrackerCrc16, BinaryHeaderVectorAndResidueZero) {
  const unsigned char header[] = {0xC4, 0xA5, 0x10, 0x00};
  EXPECT_EQ(crc16(header, 4), 0xD320);
  const unsigned char with_crc[] = {0xC4, 0xA5, 0x10, 0x00, 0x20, 0xD3};
  EXPECT_EQ(crc16(with_crc, 6), 0x0000);
}

TEST(TrackerCrc16, SlicingMatchesBitwiseOnRandomDataAndSplits) {
  std::mt19937 rng(42);
  for (int len = 0; len < 300; ++len) {
    std::vector<unsigned char> b(static_cast<std::size_t>(len));
    for (auto& x : b) x = static_cast<unsigned char>(rng());
    const std::uint16_t ref = crc16_bitwise(b.data(), b.size());
    ASSERT_EQ(crc16(b.data(), b.size()), ref) << len;
    const std::size_t split = b.size() / 3;
    ASSERT_EQ(crc16(b.data() + split, b.size() - split, crc16(b.data(), split)), ref) << len;
  }
}

TEST(TrackerCrc16, CommandFormatting) {
  using cellbench::tracker::format_ndi_command;
  EXPECT_EQ(format_ndi_command("INIT", ""), "INIT:E3A5\r");
  EXPECT_EQ(format_ndi_command("VER", "0"), "VER:065EE\r");
  EXPECT_EQ(format_ndi_command("GETINFO", "Features.Firmware.Version"),
            "GETINFO:Features.Firmware.Version0492\r");
  EXPECT_EQ(format_ndi_command("TX", "0801"), "TX:0801C19B\r");
  EXPECT_EQ(format_ndi_command("TX", "0801", false), "TX 0801\r");
  EXPECT_EQ(cellbench::tracker::format_ndi_reply("RESET"), "RESETBE6F\r");
}

}  // namespace
