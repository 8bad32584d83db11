#include "cellbench/tracker/ndi_command.hpp"

#include "cellbench/tracker/crc16.hpp"

namespace cellbench::tracker {
namespace {

void append_crc(std::string& s, std::uint16_t crc) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (int shift = 12; shift >= 0; shift -= 4) s += kHex[(crc >> shift) & 0xF];
}

}  // namespace

std::string format_ndi_command(std::string_view name, std::string_view params, bool with_crc) {
  std::string s;
  s.reserve(name.size() + params.size() + 7);
  s += name;
  s += with_crc ? ':' : ' ';
  s += params;
  if (with_crc) append_crc(s, crc16(s));
  s += '\r';
  return s;
}

std::string format_ndi_reply(std::string_view payload) {
  std::string s(payload);
  append_crc(s, crc16(payload));
  s += '\r';
  return s;
}

}  // namespace cellbench::tracker
