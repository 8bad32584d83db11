#pragma once

#include <cstdint>

namespace cellbench::tracker {

/// TX/BX reply option bits (ndicapi.h). The reply layout depends on them, so the parser is built
/// for the options the session sends.
namespace reply_option {
inline constexpr std::uint16_t kTransforms = 0x0001;   ///< transforms, port status, frame
inline constexpr std::uint16_t kToolInfo = 0x0002;     ///< tool + per-marker info
inline constexpr std::uint16_t kSingleStray = 0x0004;  ///< one active stray per port
inline constexpr std::uint16_t kMarkers = 0x0008;      ///< 3D positions of each tool's markers
inline constexpr std::uint16_t kNotNormallyReported = 0x0800;  ///< also out-of-volume data
inline constexpr std::uint16_t kPassiveStray = 0x1000;         ///< passive stray marker list
inline constexpr std::uint16_t kSupported =
    kTransforms | kToolInfo | kSingleStray | kMarkers | kNotNormallyReported | kPassiveStray;
}  // namespace reply_option

/// Port status bits (low byte of the 8-hex / u32 port status).
namespace port_status {
inline constexpr std::uint32_t kOccupied = 0x01;
inline constexpr std::uint32_t kSwitch1 = 0x02;
inline constexpr std::uint32_t kSwitch2 = 0x04;
inline constexpr std::uint32_t kSwitch3 = 0x08;
inline constexpr std::uint32_t kInitialised = 0x10;
inline constexpr std::uint32_t kEnabled = 0x20;
inline constexpr std::uint32_t kOutOfVolume = 0x40;
inline constexpr std::uint32_t kPartiallyInVolume = 0x80;
}  // namespace port_status

/// System status bits (the 4-hex / u16 word at the end of a TX/BX reply).
namespace system_status {
inline constexpr std::uint16_t kCommSyncError = 0x0001;
inline constexpr std::uint16_t kTooMuchExternalIr = 0x0002;
inline constexpr std::uint16_t kCommCrcError = 0x0004;
inline constexpr std::uint16_t kRecoverableCommError = 0x0008;
inline constexpr std::uint16_t kHardwareFailure = 0x0010;
inline constexpr std::uint16_t kHardwareChange = 0x0020;
inline constexpr std::uint16_t kPortOccupied = 0x0040;
inline constexpr std::uint16_t kPortUnoccupied = 0x0080;
}  // namespace system_status

}  // namespace cellbench::tracker
