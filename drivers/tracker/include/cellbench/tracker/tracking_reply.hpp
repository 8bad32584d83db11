#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace cellbench::tracker {

/// What a TX/BX record says about one port handle.
enum class ToolStatus : std::uint8_t { kValid, kMissing, kDisabled, kUnoccupied };

/// A 3D marker position in the tracker frame (mm).
struct MarkerPosition {
  std::array<double, 3> p_mm{};
  bool out_of_volume = false;
  /// False for an out-of-volume marker whose position the tracker did not send (option 0x0800 off).
  bool has_position = true;
};

/// One handle's record of a TX/BX reply. Quaternion (w, x, y, z) and position map tool
/// coordinates to tracker coordinates; TX rounds them to 1e-4 and 0.01 mm, so q is not exactly
/// unit.
struct ToolRecord {
  std::uint8_t handle = 0;
  ToolStatus status = ToolStatus::kMissing;
  std::array<double, 4> q_tracker_tool{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> p_tracker_tool_mm{};
  double rms_mm = 0.0;
  std::uint32_t port_status = 0;
  std::uint32_t frame = 0;  ///< device frame number (u32, wraps)
  bool has_frame = false;   ///< false only for an UNOCCUPIED record without status fields
  /// Option 0x0004 (single active stray): present when the tracker reported a position.
  bool has_single_stray = false;
  std::array<double, 3> single_stray_mm{};
  /// Option 0x0008: the tool's markers.
  std::vector<MarkerPosition> markers;
};

/// A parsed TX or BX tracking reply. Reused between replies so parsing does not allocate once
/// the vectors have grown.
struct TrackingReply {
  std::vector<ToolRecord> tools;
  /// Option 0x1000: passive strays, in the order the tracker counted them (all of them, with
  /// `has_position == false` for out-of-volume ones it did not send).
  std::vector<MarkerPosition> strays;
  std::uint16_t system_status = 0;
};

}  // namespace cellbench::tracker
