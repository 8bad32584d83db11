#include "cellbench/iso9283/trajectory.hpp"

#include <cmath>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {

void validate(const Trajectory& tr) {
  const std::string where = "cycle " + std::to_string(tr.cycle);
  const auto n = static_cast<Eigen::Index>(tr.t_s.size());
  if (tr.p_mm.cols() != n) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       where + ": " + std::to_string(tr.t_s.size()) + " times but " +
                           std::to_string(tr.p_mm.cols()) + " positions");
  }
  if (tr.q_wxyz.cols() != 0 && tr.q_wxyz.cols() != n) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       where + ": orientation count does not match the sample count");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(tr.t_s[k]) || !tr.p_mm.col(i).allFinite() ||
        (tr.q_wxyz.cols() && !tr.q_wxyz.col(i).allFinite())) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         where + " sample " + std::to_string(k) + ": non-finite value");
    }
    if (k > 0 && !(tr.t_s[k] > tr.t_s[k - 1])) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         where + " sample " + std::to_string(k) + ": time " +
                             std::to_string(tr.t_s[k]) + " s does not increase");
    }
  }
}

}  // namespace cellbench::iso9283
