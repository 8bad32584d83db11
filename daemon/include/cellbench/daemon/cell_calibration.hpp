#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>

namespace cellbench::daemon {

/// The calibration the daemon measures with: the base registration T_tracker_robot
/// (p_tracker = R p_robot + t) and the marker (TCP) offset in the flange frame.
struct CellCalibration {
  std::optional<std::int64_t> id;  ///< calibrations.id in storage, once saved
  std::array<double, 4> q_tracker_robot{1.0, 0.0, 0.0, 0.0};  ///< w x y z, unit, w >= 0
  std::array<double, 3> t_tracker_robot_mm{};
  std::array<double, 3> p_flange_tool_mm{};
  /// 1σ of the registration (rotation rad, translation mm) and of the tool offset (mm).
  std::array<double, 3> std_rotation_rad{};
  std::array<double, 3> std_translation_mm{};
  std::array<double, 3> std_p_flange_tool_mm{};
  double rms_mm = 0.0;
  double tre_mm = 0.0;  ///< predicted target registration error at the cube centre (1σ, 3D)

  /// Tracker-frame point -> robot base frame (inverse registration).
  [[nodiscard]] std::array<double, 3> p_robot_from_tracker(const std::array<double, 3>& p) const;
  /// Robot base frame point -> tracker frame.
  [[nodiscard]] std::array<double, 3> p_tracker_from_robot(const std::array<double, 3>& p) const;
  /// The marker position in the base frame for a flange pose (X Y Z mm, A B C deg).
  [[nodiscard]] std::array<double, 3> p_robot_marker(const std::array<double, 6>& flange) const;

  /// {"q_tracker_robot":[w,x,y,z],"t_tracker_robot_mm":[..],"p_flange_tool_mm":[..],
  ///  "std_rotation_rad":[..],"std_translation_mm":[..],"std_p_flange_tool_mm":[..],"rms_mm":..,
  ///  "tre_mm":..} (extra keys, such as residuals, are ignored by from_json).
  [[nodiscard]] nlohmann::json to_json() const;
  /// Throws std::invalid_argument naming the missing or bad key.
  static CellCalibration from_json(const nlohmann::json& j);
};

}  // namespace cellbench::daemon
