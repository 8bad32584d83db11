#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "cellbench/iso9283/command_path.hpp"
#include "cellbench/iso9283/orientation.hpp"
#include "cellbench/iso9283/plane_crossing.hpp"
#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::iso9283 {

/// Choices for AT/RT (8.2-8.4) and AV/RV/FV (8.6); every result echoes them.
struct PathOptions {
  std::size_t planes = 100;       ///< m, number of normal planes
  double margin_fraction = 0.05;  ///< no planes within this fraction of each segment's ends
  AssociationOptions association;
  /// AV/RV/FV use only planes at least this fraction of their segment's length from both ends of
  /// the segment (the constant-velocity part) [U: ISO leaves the window open].
  double velocity_margin_fraction = 0.2;
  /// A plane enters AT/RT only if crossed by at least this many cycles; 0 = every cycle (ISO:
  /// barycentre over all n). Excluded planes are listed, never dropped silently.
  std::size_t min_cycles_per_plane = 0;
  OrientationFrame frame = OrientationFrame::kBase;
};

/// Result at one normal plane.
struct PlaneResult {
  NormalPlane plane;
  std::size_t n = 0;  ///< cycles that crossed it
  bool used = false;  ///< entered AT/RT
  bool velocity_window = false;
  Eigen::Vector3d barycentre_mm = Eigen::Vector3d::Zero();
  double AT_mm = 0.0;  ///< |barycentre - command point|
  double RT_mm = 0.0;  ///< l_mean + 3 S_l
  double v_mean_mm_s = 0.0;
  Eigen::Vector3d AT_abc_deg = Eigen::Vector3d::Zero();  ///< |mean deviation| per component
  Eigen::Vector3d RT_abc_deg = Eigen::Vector3d::Zero();  ///< 3 S per component
};

/// What the association found in one cycle.
struct PathCycleSummary {
  int cycle = 0;
  std::size_t samples = 0;
  std::size_t crossings = 0;
  std::size_t missing = 0;
  double v_mean_mm_s = 0.0;    ///< mean over the velocity-window planes it crossed
  double v_spread_mm_s = 0.0;  ///< max - min over those planes
};

struct PathReport {
  std::vector<PlaneResult> planes;
  std::vector<PathCycleSummary> cycles;
  std::size_t planes_used = 0;
  double AT_p = 0.0;  ///< max_i |barycentre_i - command_i|
  double RT_p = 0.0;  ///< max_i (l_mean_i + 3 S_li)
  bool has_orientation = false;
  Eigen::Vector3d AT_abc_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d RT_abc_deg = Eigen::Vector3d::Zero();
  bool has_velocity = false;  ///< a commanded velocity was given and planes lie in the window
  std::size_t velocity_planes = 0;
  double v_c_mm_s = 0.0;
  double v_mean_mm_s = 0.0;
  double AV_pct = 0.0;   ///< (v_mean - v_c) / v_c * 100
  double RV_pct = 0.0;   ///< 3 S_v / v_c * 100 (read as +/-)
  double FV_mm_s = 0.0;  ///< max_j (max_i v_ij - min_i v_ij)
};

/// AT, RT (position and, with orientation in both command and samples, orientation) and AV, RV,
/// FV of n >= 2 cycles against the command path. Throws Iso9283Error on invalid trajectories, fewer
/// than 2 cycles, or when no plane is crossed by enough cycles.
[[nodiscard]] PathReport analyze_path(const CommandPath& command,
                                      const std::vector<Trajectory>& cycles,
                                      const PathOptions& options = {});

}  // namespace cellbench::iso9283
