#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace cellbench::calib {

struct CalibrationPoseSetOptions {
  int count = 24;               ///< poses to generate (>= 6 for a joint base + tool solve)
  double margin_fraction = 0.1;  ///< keep this fraction of the side away from the cube faces
  double tilt_deg = 20.0;        ///< max tilt of the flange away from R_nominal (about x/y)
  double twist_deg = 45.0;       ///< max rotation about the flange z axis
  std::uint64_t seed = 1;        ///< positions and orientations are drawn reproducibly
};

/// Flange poses (robot base frame, mm) for a base + tool calibration inside the test cube: the
/// positions spread over the cube volume (stratified, so every octant is visited), the
/// orientations varied about R_nominal around three independent axes so that the joint solve is
/// identifiable (calibrate_joint: no pure translations, no single rotation axis). Deterministic
/// for a seed. Throws CalibError(kInvalidInput) for count < 6 or a bad cube.
[[nodiscard]] std::vector<Eigen::Isometry3d> calibration_pose_set(
    const Eigen::Vector3d& cube_centre_mm, double cube_side_mm, const Eigen::Matrix3d& R_nominal,
    const CalibrationPoseSetOptions& options = {});

}  // namespace cellbench::calib
