#pragma once

#include <cstdint>
#include <string>

namespace cellbench::tracker {

/// Readable text for an `ERRORxx` code (ndicapi.h / NDI API guide wording), e.g.
/// "0x04 Invalid CRC calculated for command". Unknown codes say so with their number.
std::string ndi_error_message(std::uint8_t code);
/// Readable text for a `WARNINGxx` code ("0x00 warning" when the reply carried none).
std::string ndi_warning_message(std::uint8_t code);
/// The set bits of a TX/BX system status word, e.g. "too much external IR, port occupied".
std::string describe_system_status(std::uint16_t status);
/// The set bits of a port status word, e.g. "occupied, initialised, enabled, out of volume".
std::string describe_port_status(std::uint32_t status);

}  // namespace cellbench::tracker
