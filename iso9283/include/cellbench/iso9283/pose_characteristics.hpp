#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "cellbench/iso9283/orientation.hpp"

namespace cellbench::iso9283 {

/// One attained pose of one cycle with its command (robot base frame, mm; rotations base->tool).
struct PoseMeasurement {
  std::string pose;  ///< e.g. "P1"
  int cycle = 0;
  std::string direction;  ///< approach direction id (for vAP); empty for unidirectional data
  Eigen::Vector3d p_cmd_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_mm = Eigen::Vector3d::Zero();
  bool has_orientation = false;
  Eigen::Matrix3d R_cmd = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

/// Choices the standard leaves open; every result echoes them.
struct PoseOptions {
  OrientationFrame frame = OrientationFrame::kBase;
  /// The command of one pose must not vary between cycles by more than this (mm / deg).
  double command_tolerance_mm = 1e-3;
  double command_tolerance_deg = 1e-3;
  /// AD/RD are computed between these two poses (ISO 9283 7.3: P2 and P4) when both are present.
  std::string distance_from = "P2";
  std::string distance_to = "P4";
  /// Drift (7.6): when > 0, dAP/dRP compare the first and the last `drift_cycles` cycles per pose.
  std::size_t drift_cycles = 0;
};

/// AP and RP of one pose (7.2.1, 7.2.2), from one approach direction.
struct PoseStatistics {
  std::string pose;
  std::string direction;
  std::size_t n = 0;
  Eigen::Vector3d p_cmd_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d barycentre_mm = Eigen::Vector3d::Zero();
  double AP_p = 0.0;                                 ///< |barycentre - command| (mm)
  Eigen::Vector3d AP_xyz = Eigen::Vector3d::Zero();  ///< barycentre - command per axis (mm)
  double l_mean_mm = 0.0;                            ///< mean distance from the barycentre
  double S_l_mm = 0.0;                               ///< sample SD of those distances (n - 1)
  double RP_l = 0.0;                                 ///< l_mean + 3 S_l (mm, a radius)
  bool has_orientation = false;
  Eigen::Vector3d AP_abc_deg = Eigen::Vector3d::Zero();  ///< mean orientation deviation
  Eigen::Vector3d RP_abc_deg = Eigen::Vector3d::Zero();  ///< 3 S of the deviations (read as +/-)
};

/// vAP (7.2.3): largest distance between the barycentres of the approach directions of one pose.
struct MultiDirectionalVariation {
  std::string pose;
  std::vector<std::string> directions;
  double vAP_p = 0.0;
  bool has_orientation = false;
  Eigen::Vector3d vAP_abc_deg = Eigen::Vector3d::Zero();  ///< max |mean_h - mean_k| per component
};

/// AD and RD (7.3) between two poses, cycles paired by cycle number (and direction).
struct DistanceStatistics {
  std::string from;
  std::string to;
  std::size_t n = 0;
  double D_c_mm = 0.0;                               ///< commanded distance
  double D_mean_mm = 0.0;                            ///< mean attained distance
  double AD_p = 0.0;                                 ///< D_mean - D_c
  Eigen::Vector3d AD_xyz = Eigen::Vector3d::Zero();  ///< mean |x1-x2| - |xc1-xc2|, per axis
  double RD_p = 0.0;                                 ///< 3 S_D (read as +/-)
  Eigen::Vector3d RD_xyz = Eigen::Vector3d::Zero();
  bool has_orientation = false;
  Eigen::Vector3d AD_abc_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d RD_abc_deg = Eigen::Vector3d::Zero();
};

/// Drift (7.6): change of AP and RP between the first and the last group of cycles.
struct DriftStatistics {
  std::string pose;
  double dAP_p = 0.0;  ///< |AP_p(first) - AP_p(last)|
  double dRP_l = 0.0;  ///< |RP_l(first) - RP_l(last)|
  bool has_orientation = false;
  Eigen::Vector3d dAP_abc_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d dRP_abc_deg = Eigen::Vector3d::Zero();
};

/// Exchangeability (7.7) [U]: largest distance between the barycentres reached by several robots
/// of one type (one PoseStatistics per robot, same pose and program).
struct Exchangeability {
  std::string pose;
  std::size_t robots = 0;
  double E_p = 0.0;
  bool has_orientation = false;
  Eigen::Vector3d E_abc_deg = Eigen::Vector3d::Zero();
};

/// Everything pose data allows, in the order poses first appear.
struct PoseReport {
  std::vector<PoseStatistics> poses;
  std::vector<MultiDirectionalVariation> multi_directional;
  std::vector<DistanceStatistics> distances;  ///< empty when the pair is absent
  std::vector<DriftStatistics> drift;         ///< empty unless drift_cycles > 0
};

/// AP and RP of one pose; all measurements must carry the same pose (and direction). Needs n >= 2;
/// throws Iso9283Error on fewer, on NaN/Inf, or if the command varies beyond the tolerance.
[[nodiscard]] PoseStatistics pose_statistics(const std::vector<PoseMeasurement>& measurements,
                                             const PoseOptions& options = {});

/// vAP from the per-direction statistics of one pose (at least two directions).
[[nodiscard]] MultiDirectionalVariation multi_directional_variation(
    const std::vector<PoseStatistics>& per_direction);

/// AD/RD between measurements of two poses; pairs are matched by (direction, cycle), needs >= 2.
[[nodiscard]] DistanceStatistics distance_statistics(const std::vector<PoseMeasurement>& from,
                                                     const std::vector<PoseMeasurement>& to,
                                                     const PoseOptions& options = {});

/// dAP/dRP from the statistics at the start and at the end of the drift run.
[[nodiscard]] DriftStatistics drift_statistics(const PoseStatistics& first,
                                               const PoseStatistics& last);

/// Exchangeability from one PoseStatistics per robot (at least two).
[[nodiscard]] Exchangeability exchangeability(const std::vector<PoseStatistics>& per_robot);

/// Groups the measurements by pose and direction and computes every pose characteristic the data
/// allows (AP/RP always; vAP with >= 2 directions; AD/RD when both distance poses exist; drift).
[[nodiscard]] PoseReport analyze_poses(const std::vector<PoseMeasurement>& measurements,
                                       const PoseOptions& options = {});

}  // namespace cellbench::iso9283
