#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "cellbench/iso9283/command_path.hpp"
#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::iso9283 {

/// Parameters of the normal-plane association (8.2); every path result echoes them.
struct AssociationOptions {
  /// A crossing counts only if the interpolated crossing point lies within this distance of the
  /// plane's command point (rejects crossings of the infinite plane elsewhere on the path).
  double capture_radius_mm = 10.0;
  /// When the MP passes a plane outside the capture radius, the next `lookahead_planes` planes are
  /// tried so the walk recovers from a gap of up to that many planes.
  std::size_t lookahead_planes = 8;
  /// Velocity at a crossing = chord length / time over samples k - w .. k + 1 + w around the
  /// straddling pair (k, k + 1); w = 0 is the raw finite difference (no filter).
  std::size_t velocity_half_window = 0;
};

/// Where one cycle's measured path crosses one normal plane.
struct PlaneCrossing {
  bool found = false;
  double t_s = 0.0;                                ///< interpolated time of the crossing
  Eigen::Vector3d p_mm = Eigen::Vector3d::Zero();  ///< interpolated crossing point
  double v_mm_s = 0.0;                             ///< path speed there (see velocity_half_window)
  Eigen::Vector4d q_wxyz = Eigen::Vector4d(1, 0, 0, 0);  ///< slerp of the straddling samples
  std::size_t sample = 0;  ///< index k of the straddling pair (k, k + 1)
};

/// Finds, for each plane in path order, the first crossing of the measured path in the direction
/// of travel (signed distance from <= 0 to > 0), interpolated linearly between the two samples
/// either side: not the nearest sample, not time alignment. One forward pass over planes and
/// samples together: O(samples + planes) (times the lookahead only where the MP passes a plane
/// outside the capture radius). Planes not crossed (a cycle that stops short or starts late, a
/// gap) come back with found = false. The trajectory must be valid (see validate()).
[[nodiscard]] std::vector<PlaneCrossing> associate_crossings(
    const Trajectory& trajectory, const std::vector<NormalPlane>& planes,
    const AssociationOptions& options = {});

}  // namespace cellbench::iso9283
