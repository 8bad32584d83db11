#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace cellbench::iso9283 {

/// One load step (clause 10): the load applied at the mechanical interface and the measured MP
/// position (base frame). Each cycle needs one unloaded step (force 0) as its reference.
struct LoadStep {
  int cycle = 0;
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  ///< along one base axis, + or -
  Eigen::Vector3d p_mm = Eigen::Vector3d::Zero();
};

/// Compliance for one loading direction (+X, -X, +Y, -Y, +Z, -Z).
struct ComplianceDirection {
  std::string direction;  ///< "+X" ...
  std::size_t steps = 0;  ///< loaded steps used (over all cycles)
  double max_force_N = 0.0;
  /// Least-squares slope through the origin of displacement vs load magnitude (mm/N):
  /// c = sum F_k d_k / sum F_k^2, with d_k the displacement from the cycle's unloaded position.
  Eigen::Vector3d compliance_mm_per_N = Eigen::Vector3d::Zero();
  double compliance_along_mm_per_N = 0.0;  ///< component along the load direction
  double max_displacement_mm = 0.0;        ///< largest |d_k|
};

struct ComplianceReport {
  std::vector<ComplianceDirection>
      directions;  ///< in the order +X, -X, +Y, -Y, +Z, -Z (present ones)
};

/// Static compliance from load-step data. Throws Iso9283Error if a load is not along a base axis
/// (off-axis part above 1 % of its magnitude) or a cycle with loaded steps has no unloaded step.
[[nodiscard]] ComplianceReport static_compliance(const std::vector<LoadStep>& steps);

}  // namespace cellbench::iso9283
