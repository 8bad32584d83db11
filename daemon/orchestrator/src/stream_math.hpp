#pragma once

// Small computations on the robot and tracker streams (internal to the orchestrator).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"
#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::orchestrator {

/// Visible frames only.
std::vector<daemon::TrackerObservation> visible(const std::vector<daemon::TrackerObservation>& f);

/// RMS 3D distance of the frames from their mean (mm); the frames must not be empty.
double spread_rms_mm(const std::vector<daemon::TrackerObservation>& frames);

/// Mean marker position and per-axis sample SD (0 with one frame).
struct MarkerMean {
  std::array<double, 3> mean_mm{};
  std::array<double, 3> sd_mm{};
};
MarkerMean mean_marker(const std::vector<daemon::TrackerObservation>& frames);

/// Mean flange pose (X Y Z mm, A B C deg): positions averaged, orientations averaged as
/// quaternions (safe near B = +-90 deg where A and C are ambiguous).
std::array<double, 6> mean_pose(const std::vector<daemon::RobotObservation>& states);

/// Visible frames as a trajectory in the robot base frame: t_s = (t_host_us - t0_us) * time_scale
/// (program seconds); equal time stamps are dropped so t_s strictly increases.
iso9283::Trajectory to_trajectory(const std::vector<daemon::TrackerObservation>& frames,
                                  const daemon::CellCalibration& calibration, std::int64_t t0_us,
                                  double time_scale, int cycle);

/// Appends `more` (later samples) to `into`, keeping t_s strictly increasing.
void append(iso9283::Trajectory& into, const iso9283::Trajectory& more);

inline Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> arr3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace cellbench::orchestrator
