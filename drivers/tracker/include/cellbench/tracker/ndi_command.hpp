#pragma once

#include <string>
#include <string_view>

namespace cellbench::tracker {

/// Formats a command for the wire. With `with_crc` (default): `NAME:params` + CRC16 (4 upper-case
/// hex) + CR, the CRC covering the name, the colon and the parameters. Without: `NAME params` + CR
/// (the space form, which the tracker accepts without a CRC).
std::string format_ndi_command(std::string_view name, std::string_view params,
                               bool with_crc = true);

/// Appends the 4 upper-case hex digits of CRC16(payload) and a CR: a reply as a tracker sends it.
std::string format_ndi_reply(std::string_view payload);

}  // namespace cellbench::tracker
