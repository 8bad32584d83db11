#pragma once
// Private helpers for the hand-written NDI reply parsers. The NDI TX layout is fixed-width
// (sign + digits with an implied decimal point, upper-case hex); a general tokeniser or sscanf
// would copy and re-scan, so the parsers read each field in place with these table lookups.

#include <array>
#include <cstdint>
#include <cstring>

namespace cellbench::tracker::wire {

inline constexpr std::array<std::int8_t, 256> kHexValue = [] {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t) v = -1;
  for (int i = 0; i < 10; ++i) t[static_cast<std::size_t>('0' + i)] = static_cast<std::int8_t>(i);
  for (int i = 0; i < 6; ++i) {
    t[static_cast<std::size_t>('A' + i)] = static_cast<std::int8_t>(10 + i);
    t[static_cast<std::size_t>('a' + i)] = static_cast<std::int8_t>(10 + i);
  }
  return t;
}();

/// Reads N hex digits at p into out; false if any is not a hex digit (unrolled).
template <int N>
inline bool hex(const char* p, std::uint32_t& out) noexcept {
  std::uint32_t v = 0;
  int bad = 0;
  for (int i = 0; i < N; ++i) {
    const std::int8_t d = kHexValue[static_cast<unsigned char>(p[i])];
    bad |= d;
    v = (v << 4U) | static_cast<std::uint32_t>(d & 0x0F);
  }
  out = v;
  return bad >= 0;
}

/// Reads a sign and D decimal digits at p (e.g. "+001234"); false if malformed (unrolled).
template <int D>
inline bool signed_decimal(const char* p, std::int32_t& out) noexcept {
  const char s = p[0];
  std::int32_t v = 0;
  unsigned bad = static_cast<unsigned>(s != '+') & static_cast<unsigned>(s != '-');
  for (int i = 1; i <= D; ++i) {
    const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(p[i])) - '0';
    bad |= static_cast<unsigned>(d > 9);
    v = v * 10 + static_cast<std::int32_t>(d);
  }
  out = s == '-' ? -v : v;
  return bad == 0;
}

/// Sign + D decimal digits (D <= 7) with SWAR arithmetic: loads 8 bytes starting at the first
/// digit, so the caller guarantees 8 readable bytes from p + 1. Same result as signed_decimal<D>.
template <int D>
inline bool signed_decimal_swar(const char* p, std::int32_t& out) noexcept {
  static_assert(D >= 1 && D <= 7);
  const char s = p[0];
  std::uint64_t v = 0;
  std::memcpy(&v, p + 1, 8);  // little-endian: the first digit in the low byte
  constexpr std::uint64_t kMask = (std::uint64_t{1} << (8 * D)) - 1;
  v = (v & kMask) - (0x3030303030303030ULL & kMask);
  // Every byte must be 0..9: no borrow (bit 7 clear) and no value above 9.
  const std::uint64_t bad_bits =
      (v | (v + (0x7676767676767676ULL & kMask))) & 0x8080808080808080ULL & kMask;
  v <<= 8 * (8 - D);  // leading zero digits
  v = (v * 10) + (v >> 8);
  v = ((v & 0x000000FF000000FFULL) * (100 + (1000000ULL << 32))) +
      (((v >> 16) & 0x000000FF000000FFULL) * (1 + (10000ULL << 32)));
  const auto value = static_cast<std::int32_t>(v >> 32);
  out = s == '-' ? -value : value;
  return bad_bits == 0 && (s == '+' || s == '-');
}

/// Reads `n` hex digits at p into out; false if any is not a hex digit.
inline bool hex(const char* p, int n, std::uint32_t& out) noexcept {
  std::uint32_t v = 0;
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    const std::int8_t d = kHexValue[static_cast<unsigned char>(p[i])];
    bad |= d;  // negative if any digit is invalid
    v = (v << 4U) | static_cast<std::uint32_t>(d & 0x0F);
  }
  out = v;
  return bad >= 0;
}

/// Reads a sign and `digits` decimal digits at p (e.g. "+001234"); false if malformed.
inline bool signed_decimal(const char* p, int digits, std::int32_t& out) noexcept {
  const char s = p[0];
  if (s != '+' && s != '-') return false;
  std::int32_t v = 0;
  unsigned bad = 0;
  for (int i = 1; i <= digits; ++i) {
    const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(p[i])) - '0';
    bad |= static_cast<unsigned>(d > 9);
    v = v * 10 + static_cast<std::int32_t>(d);
  }
  out = s == '-' ? -v : v;
  return bad == 0;
}

inline std::uint16_t le16(const unsigned char* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8U));
}
inline std::uint32_t le32(const unsigned char* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}
inline float lef32(const unsigned char* p) noexcept {
  const std::uint32_t bits = le32(p);
  float f = 0.0F;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace cellbench::tracker::wire
