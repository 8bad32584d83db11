#pragma once

#include <array>
#include <optional>

#include "cellbench/kuka/kuka_pose.hpp"

namespace cellbench::sim_krc {

/// One joint in modified (Craig) DH: alpha_{i-1}, a_{i-1}, d_i, theta offset; KUKA axis value q
/// maps to theta = sign * q + theta_offset.
struct DhJoint {
  double alpha_deg = 0.0;
  double a_mm = 0.0;
  double d_mm = 0.0;
  double theta_offset_deg = 0.0;
  double sign = 1.0;
  double min_deg = -180.0;
  double max_deg = 180.0;
};

/// A KR16-class 6R arm with spherical wrist (KR 16 arc HW parameters from
/// reference/kinematics.md; d6 = 200 mm flange, limits from ARTE).
struct Kr16Parameters {
  std::array<DhJoint, 6> joints;
  kuka::KukaPose flange_tcp;  ///< TOOL frame on the flange ($TOOL), identity by default

  static Kr16Parameters nominal();
};

/// Forward and inverse kinematics of the flange/TCP in the robot base frame ($ROBROOT = $BASE).
class Kr16Kinematics {
 public:
  explicit Kr16Kinematics(const Kr16Parameters& params);

  const Kr16Parameters& parameters() const { return params_; }
  /// TCP pose for axis values A1..A6 [deg].
  kuka::KukaPose forward(const kuka::JointsDeg& q_deg) const;
  /// Axis values reaching `tcp` (within 1e-6 mm / 1e-6 deg), starting from `seed` and then a few
  /// standard seeds; nullopt if none converges inside the joint limits.
  std::optional<kuka::JointsDeg> inverse(const kuka::KukaPose& tcp,
                                         const kuka::JointsDeg& seed) const;
  bool within_limits(const kuka::JointsDeg& q_deg) const;

 private:
  std::optional<kuka::JointsDeg> solve_from(const kuka::KukaPose& tcp,
                                            const kuka::JointsDeg& seed) const;
  Kr16Parameters params_;
};

}  // namespace cellbench::sim_krc
