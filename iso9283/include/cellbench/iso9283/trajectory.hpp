#pragma once

#include <Eigen/Core>
#include <vector>

namespace cellbench::iso9283 {

/// Time-stamped attained samples of one cycle (robot base frame), as the daemon records them and
/// the path CSV holds them. Struct of arrays so 10^6-sample cycles stay compact.
struct Trajectory {
  int cycle = 0;
  std::vector<double> t_s;  ///< strictly increasing
  Eigen::Matrix3Xd p_mm;    ///< one column per sample
  /// Orientation as unit quaternions (w, x, y, z) per column, base -> tool; empty (0 columns) when
  /// the recording has no orientation.
  Eigen::Matrix4Xd q_wxyz;

  [[nodiscard]] std::size_t size() const { return t_s.size(); }
  [[nodiscard]] bool has_orientation() const { return q_wxyz.cols() > 0; }
};

/// Throws Iso9283Error unless sizes match, values are finite and t_s strictly increases; names the
/// cycle and the sample index.
void validate(const Trajectory& trajectory);

}  // namespace cellbench::iso9283
