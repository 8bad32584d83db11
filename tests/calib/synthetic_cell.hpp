#pragma once
// Seeded synthetic robot cells for the calibration tests: a known base registration, a known tool
// offset, flange poses spread over a working volume with wrist rotations, and tracker points with
// isotropic Gaussian noise of a stated per-axis sigma.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "cellbench/calib/kuka_abc.hpp"

namespace cellbench::calib::test {

struct ToolCell {
  Eigen::Isometry3d T_tracker_robot = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p_flange_tool_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_flange_tool = Eigen::Matrix3d::Identity();
  std::vector<Eigen::Isometry3d> T_robot_flange;
  Eigen::Matrix3Xd p_tracker_mm;                     // noisy tracker measurement of the tool point
  std::vector<Eigen::Quaterniond> q_tracker_target;  // exact target orientation (6-DoF target)
};

struct ToolCellSpec {
  std::uint64_t seed = 1;
  int n = 40;
  double noise_mm = 0.05;
  /// Wrist rotations: A, B, C uniform in +-this about a tool-down orientation (deg).
  double rotation_spread_deg = 40.0;
  double half_side_mm = 300.0;
};

inline Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
}

inline ToolCell make_tool_cell(const ToolCellSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  ToolCell c;
  c.T_tracker_robot.linear() = random_rotation(rng).toRotationMatrix();
  c.T_tracker_robot.translation() = Eigen::Vector3d(1200.0, -400.0, 2000.0);
  c.p_flange_tool_mm = Eigen::Vector3d(10.0, -20.0, 150.0);
  c.R_flange_tool = rotation_from_kuka_abc_deg(30.0, -10.0, 5.0);
  c.p_tracker_mm.resize(3, spec.n);
  for (int i = 0; i < spec.n; ++i) {
    const double s = spec.rotation_spread_deg;
    const Eigen::Isometry3d F = pose_from_kuka_xyzabc(
        1000.0 + spec.half_side_mm * uni(rng), spec.half_side_mm * uni(rng),
        1000.0 + spec.half_side_mm * uni(rng), s * uni(rng), s * uni(rng), 180.0 + s * uni(rng));
    c.T_robot_flange.push_back(F);
    c.p_tracker_mm.col(i) = c.T_tracker_robot * (F * c.p_flange_tool_mm) +
                            spec.noise_mm * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    c.q_tracker_target.emplace_back(c.T_tracker_robot.linear() * F.linear() * c.R_flange_tool);
  }
  return c;
}

}  // namespace cellbench::calib::test
