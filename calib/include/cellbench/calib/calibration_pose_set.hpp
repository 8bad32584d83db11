#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace cellbench::calib {

struct CalibrationPoseSetOptions {
  int count = 24;                ///< poses to generate (>= 6 for a joint base + tool solve)
  double margin_fraction = 0.1;  ///< keep this fraction of the side away from the cube faces
  double tilt_deg = 20.0;        ///< max rotation about the flange x and y axes (> 0)
  double twist_deg = 45.0;       ///< max rotation about the flange z axis (>= 0)
  std::uint64_t seed = 1;        ///< positions and orientations are drawn reproducibly
};

/// Poses for a base + tool calibration inside the test cube (robot base frame, mm):
/// translation() is the *measuring-point* (marker) position, linear() the flange orientation
/// R_base_flange. The caller converts to the commanded flange position with
/// iso9283::TestCube::flange_position(p, R, p_flange_mp) (p - R p_flange_mp).
///
/// Positions are stratified over the eight octants of the cube shrunk by `margin_fraction` of the
/// side on every face (pose i lies in octant i mod 8, uniformly inside it), so every octant is
/// visited once `count >= 8`. Orientations are R_nominal * Rx(a) * Ry(b) * Rz(c) (flange-frame
/// rotations) with a, b in [-tilt, tilt] and c in [-twist, twist], each axis a Latin hypercube
/// (one value per equal sub-interval, randomly paired), so rotations about three independent axes
/// occur and calibrate_joint is identifiable (no pure translations, no single rotation axis). The
/// set is checked: the orientations must move every flange direction (smallest eigenvalue of
/// sum (R_i - mean R)^T (R_i - mean R) at least 1 % of the largest), else another draw is made.
///
/// Deterministic for a seed on every platform (own generator arithmetic, no std distributions).
/// Throws CalibError(kInvalidInput) for count < 6, a non-finite centre, a non-positive or
/// non-finite side, margin_fraction outside [0, 0.5), tilt_deg not in (0, 90], twist_deg not in
/// [0, 180], or an R_nominal that is not a rotation.
[[nodiscard]] std::vector<Eigen::Isometry3d> calibration_pose_set(
    const Eigen::Vector3d& cube_centre_mm, double cube_side_mm, const Eigen::Matrix3d& R_nominal,
    const CalibrationPoseSetOptions& options = {});

}  // namespace cellbench::calib
