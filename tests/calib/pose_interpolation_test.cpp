#include "cellbench/calib/pose_interpolation.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

Eigen::Isometry3d pose(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.translation() = p;
  return T;
}

TEST(PoseInterpolation, LinearPositionSlerpRotation) {
  const Eigen::Vector3d axis(1, 2, -1);
  const Eigen::Isometry3d a = pose(0.2, axis, {0, 0, 0});
  const Eigen::Isometry3d b = pose(1.0, axis, {100, -50, 20});
  const Eigen::Isometry3d m = interpolate_pose(a, b, 0.25);
  EXPECT_LT((m.translation() - Eigen::Vector3d(25, -12.5, 5)).norm(), 1e-12);
  // Constant angular velocity: a quarter of the way from 0.2 to 1.0 rad about the same axis.
  EXPECT_LT((m.linear() - pose(0.4, axis, {0, 0, 0}).linear()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((interpolate_pose(a, b, 0.0).matrix() - a.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((interpolate_pose(a, b, 1.0).matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PoseInterpolation, TakesTheShortWayRound) {
  // 170 deg and -170 deg about z are 20 deg apart through 180 deg.
  const Eigen::Isometry3d a = pose(170.0 * M_PI / 180, Eigen::Vector3d::UnitZ(), {0, 0, 0});
  const Eigen::Isometry3d b = pose(-170.0 * M_PI / 180, Eigen::Vector3d::UnitZ(), {0, 0, 0});
  const Eigen::Isometry3d m = interpolate_pose(a, b, 0.5);
  EXPECT_LT(
      (m.linear() - pose(M_PI, Eigen::Vector3d::UnitZ(), {0, 0, 0}).linear()).cwiseAbs().maxCoeff(),
      1e-9);
}

TEST(PoseInterpolation, StreamLookupRespectsRangeAndGaps) {
  const std::vector<double> t{0.0, 0.004, 0.008, 0.5, 0.504};
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 5; ++i)
    poses.push_back(pose(0.1 * i, Eigen::Vector3d::UnitX(), {1.0 * i, 0, 0}));
  const auto p = pose_at(t, poses, 0.006, 0.05);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->translation().x(), 1.5, 1e-12);
  EXPECT_TRUE(pose_at(t, poses, 0.504, 0.05).has_value());  // the last stamp itself
  EXPECT_FALSE(pose_at(t, poses, -0.001, 0.05).has_value());
  EXPECT_FALSE(pose_at(t, poses, 0.6, 0.05).has_value());
  EXPECT_FALSE(pose_at(t, poses, 0.2, 0.05).has_value());  // inside the 0.49 s dropout

  Eigen::Matrix3Xd pts(3, 5);
  for (int i = 0; i < 5; ++i) pts.col(i) = poses[static_cast<std::size_t>(i)].translation();
  const auto q = point_at(t, pts, 0.002, 0.05);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(q->x(), 0.5, 1e-12);
}

TEST(PoseInterpolation, BadStreamsAreRejected) {
  const std::vector<double> t{0.0, 0.004, 0.004};
  const std::vector<Eigen::Isometry3d> poses(3, Eigen::Isometry3d::Identity());
  EXPECT_THROW((void)pose_at(t, poses, 0.004, 1.0), CalibError);
  const std::vector<double> short_t{0.0, 0.004};
  EXPECT_THROW((void)pose_at(short_t, poses, 0.002, 1.0), CalibError);
}

}  // namespace
}  // namespace cellbench::calib
