#include "cellbench/cli/pose_table.hpp"

#include <cmath>
#include <optional>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/cli/csv_table.hpp"

namespace cellbench::cli {

PoseTable read_pose_table(const std::string& path) {
  const CsvTable csv = CsvTable::read_file(path);
  const char* names[9] = {"x", "y", "z", "a", "b", "c", "tracker_x", "tracker_y", "tracker_z"};
  std::size_t cols[9];
  for (int k = 0; k < 9; ++k) cols[k] = csv.require_column(names[k]);
  const char* qnames[4] = {"tracker_qw", "tracker_qx", "tracker_qy", "tracker_qz"};
  std::optional<std::size_t> qcols[4];
  int present = 0;
  for (int k = 0; k < 4; ++k) {
    qcols[k] = csv.find_column(qnames[k]);
    present += qcols[k] ? 1 : 0;
  }
  if (present != 0 && present != 4) {
    throw CsvError(path +
                   ": a 6-DoF target needs all of tracker_qw, tracker_qx, tracker_qy, "
                   "tracker_qz (found " +
                   std::to_string(present) + " of them)");
  }
  const auto weight_col = csv.find_column("weight");
  PoseTable t;
  const auto n = static_cast<Eigen::Index>(csv.row_count());
  t.p_tracker_mm.resize(3, n);
  if (weight_col) t.weights.resize(n);
  for (std::size_t r = 0; r < csv.row_count(); ++r) {
    double v[9];
    for (int k = 0; k < 9; ++k) v[k] = csv.number(r, cols[k]);
    t.T_robot_flange.push_back(calib::pose_from_kuka_xyzabc(v[0], v[1], v[2], v[3], v[4], v[5]));
    const auto i = static_cast<Eigen::Index>(r);
    t.p_tracker_mm.col(i) = Eigen::Vector3d(v[6], v[7], v[8]);
    const std::string where = path + ":" + std::to_string(csv.line_of(r));
    if (present == 4) {
      const Eigen::Quaterniond q(csv.number(r, *qcols[0]), csv.number(r, *qcols[1]),
                                 csv.number(r, *qcols[2]), csv.number(r, *qcols[3]));
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        throw CsvError(where + ": tracker quaternion has norm " + std::to_string(q.norm()) +
                       ", expected 1 (order is qw,qx,qy,qz)");
      }
      t.q_tracker_target.push_back(q.normalized());
    }
    if (weight_col) {
      const double w = csv.number(r, *weight_col);
      if (!(w > 0.0)) {
        throw CsvError(where + ": column 'weight': weights must be positive, got " +
                       csv.text(r, *weight_col));
      }
      t.weights(i) = w;
    }
    t.lines.push_back(csv.line_of(r));
  }
  return t;
}

}  // namespace cellbench::cli
