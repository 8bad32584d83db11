#pragma once
// Seeded synthetic stationary measurements for the daemon's calibration components: a known base
// registration and marker offset, flange poses from calib::calibration_pose_set at the simulated
// cube, and tracker points with isotropic Gaussian noise of a stated per-axis sigma.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "cellbench/calib/calibration_pose_set.hpp"
#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/stationary_measurement.hpp"

namespace cellbench::daemon::test {

inline const Eigen::Vector3d kCubeCentre(1200.0, 0.0, 1000.0);
constexpr double kCubeSide = 500.0;
inline const std::array<double, 3> kNominalTool{0.0, 0.0, 150.0};

inline Eigen::Vector3d v3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> a3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline std::array<double, 6> kuka_pose(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d abc = calib::kuka_abc_deg_from_rotation(T.linear());
  return {T.translation().x(), T.translation().y(), T.translation().z(), abc.x(), abc.y(), abc.z()};
}

inline Eigen::Isometry3d iso(const CellCalibration& c) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(c.q_tracker_robot[0], c.q_tracker_robot[1], c.q_tracker_robot[2],
                                  c.q_tracker_robot[3])
                   .normalized()
                   .toRotationMatrix();
  T.translation() = v3(c.t_tracker_robot_mm);
  return T;
}

/// The ground truth: tracker 2.5 m away, rotated; marker 3 mm / -2 mm / +2 mm off the nominal tool.
inline CellCalibration truth() {
  CellCalibration c;
  const Eigen::Quaterniond q(calib::rotation_from_kuka_abc_deg(110.0, -20.0, 35.0));
  c.q_tracker_robot = {q.w(), q.x(), q.y(), q.z()};
  if (c.q_tracker_robot[0] < 0) {
    for (double& x : c.q_tracker_robot) x = -x;
  }
  c.t_tracker_robot_mm = {-500.0, 2500.0, 300.0};
  c.p_flange_tool_mm = {3.0, -2.0, 152.0};
  return c;
}

inline Eigen::Matrix3d nominal_orientation() {
  return calib::rotation_from_kuka_abc_deg(0.0, -45.0, 180.0);
}

/// Measurements at the calibration pose set for `seed`; the robot reports the commanded flange pose
/// exactly, the tracker sees the true marker with noise.
inline std::vector<StationaryMeasurement> measurements(const CellCalibration& truth_cal,
                                                       std::uint64_t seed, double noise_mm,
                                                       int count = 24,
                                                       const std::string& prefix = "cal") {
  const auto poses = calib::calibration_pose_set(kCubeCentre, kCubeSide, nominal_orientation(),
                                                 {.count = count, .seed = seed});
  std::mt19937_64 rng(seed * 7919 + 13);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<StationaryMeasurement> out;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Eigen::Isometry3d F = poses[i];
    F.translation() = poses[i].translation() - poses[i].linear() * v3(kNominalTool);
    StationaryMeasurement m;
    m.label = prefix + std::to_string(i + 1);
    m.index = static_cast<int>(i);
    m.t_host_us = static_cast<std::int64_t>(i) * 5'000'000;
    m.pose_cmd_robot = kuka_pose(F);
    m.pose_robot = m.pose_cmd_robot;
    const Eigen::Vector3d p = iso(truth_cal) * (F * v3(truth_cal.p_flange_tool_mm)) +
                              noise_mm * Eigen::Vector3d(g(rng), g(rng), g(rng));
    m.p_tracker_mm = a3(p);
    m.sd_tracker_mm = {noise_mm, noise_mm, noise_mm};
    m.tracker_frames = 60;
    m.robot_states = 250;
    out.push_back(m);
  }
  return out;
}

}  // namespace cellbench::daemon::test
