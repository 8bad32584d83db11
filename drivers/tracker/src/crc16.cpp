#include "cellbench/tracker/crc16.hpp"

#include <array>
#include <cstring>

namespace cellbench::tracker {
namespace {

using Tables = std::array<std::array<std::uint16_t, 256>, 8>;

constexpr Tables make_tables() {
  Tables t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? (c >> 1U) ^ 0xA001U : c >> 1U;
    t[0][i] = static_cast<std::uint16_t>(c);
  }
  for (unsigned i = 0; i < 256; ++i) {
    for (std::size_t s = 1; s < 8; ++s) {
      const unsigned prev = t[s - 1][i];
      t[s][i] = static_cast<std::uint16_t>((prev >> 8U) ^ t[0][prev & 0xFFU]);
    }
  }
  return t;
}

constexpr Tables kTables = make_tables();

}  // namespace

std::uint16_t crc16(const void* data, std::size_t size, std::uint16_t crc) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  unsigned c = crc;
  // Slicing-by-8: eight bytes per step; the running CRC only touches the first two.
  while (size >= 8) {
    const unsigned b0 = p[0] ^ (c & 0xFFU);
    const unsigned b1 = p[1] ^ (c >> 8U);
    c = kTables[7][b0] ^ kTables[6][b1] ^ kTables[5][p[2]] ^ kTables[4][p[3]] ^ kTables[3][p[4]] ^
        kTables[2][p[5]] ^ kTables[1][p[6]] ^ kTables[0][p[7]];
    p += 8;
    size -= 8;
  }
  while (size-- > 0) c = (c >> 8U) ^ kTables[0][(c ^ *p++) & 0xFFU];
  return static_cast<std::uint16_t>(c);
}

std::uint16_t crc16_bitwise(const void* data, std::size_t size, std::uint16_t crc) noexcept {
  static constexpr int kOddParity[16] = {0, 1, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 1, 0};
  const auto* p = static_cast<const unsigned char*>(data);
  unsigned c = crc;
  for (std::size_t i = 0; i < size; ++i) {
    unsigned d = (p[i] ^ (c & 0xFFU)) & 0xFFU;
    c >>= 8U;
    if (kOddParity[d & 0x0FU] ^ kOddParity[d >> 4U]) c ^= 0xC001U;
    d <<= 6U;
    c ^= d;
    d <<= 1U;
    c ^= d;
  }
  return static_cast<std::uint16_t>(c & 0xFFFFU);
}

}  // namespace cellbench::tracker
