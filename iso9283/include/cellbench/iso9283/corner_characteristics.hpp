#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "cellbench/iso9283/command_path.hpp"
#include "cellbench/iso9283/settling_characteristics.hpp"
#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::iso9283 {

/// Choices for the cornering deviations (8.5) [U: window and combination]; results echo them.
struct CornerOptions {
  /// The corner region runs from the normal plane of the incoming segment `window_mm` before the
  /// corner to the normal plane of the outgoing segment `window_mm` after it; 0 = half the shorter
  /// adjacent segment.
  double window_mm = 0.0;
  /// A window plane counts as crossed only within this distance of its command point; 0 = window.
  double capture_radius_mm = 0.0;
  /// Per corner, over the cycles.
  CycleCombination combination = CycleCombination::kMean;
};

/// CR and CO at one corner.
struct CornerResult {
  PathCorner corner;
  double window_mm = 0.0;
  std::vector<int> cycles;    ///< cycles that went through the corner region
  std::vector<double> CR_mm;  ///< per cycle: smallest distance from the corner to the path
  std::vector<double> CO_mm;  ///< per cycle: largest overshoot beyond the outgoing segment
  std::size_t missing = 0;    ///< cycles that did not pass both window planes
  double CR = 0.0;            ///< combined over cycles
  double CO = 0.0;
};

struct CornerReport {
  std::vector<CornerResult> corners;
  double CR_mm = 0.0;  ///< max over corners
  double CO_mm = 0.0;
};

/// Cornering round-off error CR (smallest distance between the corner point and the attained path,
/// exact point-to-segment distance) and cornering overshoot CO (largest distance of the attained
/// path beyond the outgoing segment's line, measured towards the outside of the corner, from the
/// point of closest approach to the end of the window; 0 if it stays inside). Throws if the path
/// has no corners or a corner was passed by no cycle.
[[nodiscard]] CornerReport analyze_corners(const CommandPath& command,
                                           const std::vector<Trajectory>& cycles,
                                           const CornerOptions& options = {});

}  // namespace cellbench::iso9283
