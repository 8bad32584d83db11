#include "cellbench/calib/pose_interpolation.hpp"

#include <algorithm>
#include <cstddef>
#include <string>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

// Index i of the sample with stamps[i] <= t < stamps[i+1] (or the last interval when t equals the
// last stamp); nullopt outside the stream or across a gap.
std::optional<std::size_t> bracket(std::span<const double> stamps_s, double t_s, double max_gap_s) {
  if (stamps_s.size() < 2 || !(t_s >= stamps_s.front()) || !(t_s <= stamps_s.back())) {
    return std::nullopt;
  }
  auto it = std::upper_bound(stamps_s.begin(), stamps_s.end(), t_s);
  std::size_t hi = static_cast<std::size_t>(it - stamps_s.begin());
  if (hi == stamps_s.size()) hi = stamps_s.size() - 1;
  const std::size_t lo = hi - 1;
  const double dt = stamps_s[hi] - stamps_s[lo];
  if (!(dt > 0.0)) {
    throw CalibError(CalibErrorKind::kInvalidInput, "stamps must be strictly increasing (samples " +
                                                        std::to_string(lo) + " and " +
                                                        std::to_string(hi) + ")");
  }
  if (dt > max_gap_s) return std::nullopt;
  return lo;
}

}  // namespace

Eigen::Isometry3d interpolate_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                   double alpha) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(alpha, qb).normalized().toRotationMatrix();  // slerp takes the short way
  out.translation() = (1.0 - alpha) * a.translation() + alpha * b.translation();
  return out;
}

std::optional<Eigen::Isometry3d> pose_at(std::span<const double> stamps_s,
                                         std::span<const Eigen::Isometry3d> poses, double t_s,
                                         double max_gap_s) {
  if (stamps_s.size() != poses.size()) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "mismatched counts: " + std::to_string(stamps_s.size()) + " stamps but " +
                         std::to_string(poses.size()) + " poses");
  }
  const auto lo = bracket(stamps_s, t_s, max_gap_s);
  if (!lo) return std::nullopt;
  const double alpha = (t_s - stamps_s[*lo]) / (stamps_s[*lo + 1] - stamps_s[*lo]);
  return interpolate_pose(poses[*lo], poses[*lo + 1], alpha);
}

std::optional<Eigen::Vector3d> point_at(std::span<const double> stamps_s,
                                        const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                                        double t_s, double max_gap_s) {
  if (stamps_s.size() != static_cast<std::size_t>(points.cols())) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "mismatched counts: " + std::to_string(stamps_s.size()) + " stamps but " +
                         std::to_string(points.cols()) + " points");
  }
  const auto lo = bracket(stamps_s, t_s, max_gap_s);
  if (!lo) return std::nullopt;
  const auto i = static_cast<Eigen::Index>(*lo);
  const double alpha = (t_s - stamps_s[*lo]) / (stamps_s[*lo + 1] - stamps_s[*lo]);
  return Eigen::Vector3d((1.0 - alpha) * points.col(i) + alpha * points.col(i + 1));
}

}  // namespace cellbench::calib
