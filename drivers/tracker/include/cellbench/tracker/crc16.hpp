#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace cellbench::tracker {

/// CRC-16/ARC (poly 0x8005 reflected 0xA001, init 0, no final xor) as the NDI Combined API uses on
/// every command and reply. Table-driven, slicing-by-8 (eight 256-entry tables, 4 KiB, built at
/// compile time). `crc` continues a running CRC, so crc16(b, crc16(a)) == crc16(a ‖ b).
std::uint16_t crc16(const void* data, std::size_t size, std::uint16_t crc = 0) noexcept;

inline std::uint16_t crc16(std::string_view text, std::uint16_t crc = 0) noexcept {
  return crc16(text.data(), text.size(), crc);
}

/// The reference bit-serial NDI routine (odd-parity form from ndicapi.cxx); used by the tests to
/// check the table-driven version, not on the data path.
std::uint16_t crc16_bitwise(const void* data, std::size_t size, std::uint16_t crc = 0) noexcept;

}  // namespace cellbench::tracker
