#include "cellbench/calib/pivot_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/kuka_abc.hpp"

namespace cellbench::calib {
namespace {

// Flange poses that keep the tool tip t on the pivot p: F_i = (R_i, p - R_i t), with robot
// position noise sigma per axis.
std::vector<Eigen::Isometry3d> pivot_poses(std::uint64_t seed, int n, const Eigen::Vector3d& t,
                                           const Eigen::Vector3d& pivot, double sigma,
                                           double spread_deg) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d R = rotation_from_kuka_abc_deg(
        spread_deg * uni(rng), spread_deg * uni(rng), 180.0 + spread_deg * uni(rng));
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    F.linear() = R;
    F.translation() = pivot - R * t + Eigen::Vector3d(g(rng), g(rng), g(rng));
    out.push_back(F);
  }
  return out;
}

TEST(PivotCalibration, RecoversTipAndPivot) {
  const Eigen::Vector3d t(5.0, -8.0, 180.0);
  const Eigen::Vector3d pivot(1100.0, 250.0, 400.0);
  const auto exact = pivot_poses(1, 12, t, pivot, 0.0, 30.0);
  const PivotCalibrationResult r = calibrate_pivot(exact);
  EXPECT_LT((r.p_flange_tool_mm - t).norm(), 1e-8);
  EXPECT_LT((r.p_robot_pivot_mm - pivot).norm(), 1e-8);
  EXPECT_LT(r.rms_mm, 1e-8);

  // sigma = 0.02 mm of robot position noise, 30 poses rotated +-30 deg: the tip error is sigma
  // over the rotational lever (sin 30 deg ~ 0.5), i.e. ~sigma / (0.5 sqrt(N)) = 7 um; the
  // bound is 0.05 mm. The per-pose residuals scatter at ~sigma sqrt(3).
  const auto noisy = pivot_poses(2, 30, t, pivot, 0.02, 30.0);
  const PivotCalibrationResult rn = calibrate_pivot(noisy);
  EXPECT_LT((rn.p_flange_tool_mm - t).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT((rn.p_robot_pivot_mm - pivot).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_NEAR(rn.rms_mm, 0.02 * std::sqrt(3.0), 0.02);
  EXPECT_EQ(rn.residuals_mm.size(), 30U);
  EXPECT_GT(rn.relative_singular_value, 0.05);
}

TEST(PivotCalibration, OneRotationAxisIsUnidentifiable) {
  const Eigen::Vector3d t(5.0, -8.0, 180.0);
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 10; ++i) {
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    F.linear() = Eigen::AngleAxisd(0.3 * i, axis).toRotationMatrix();
    F.translation() = Eigen::Vector3d(900, 0, 500) - F.linear() * t;
    poses.push_back(F);
  }
  try {
    (void)calibrate_pivot(poses);
    FAIL() << "expected kUnidentifiable";
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kUnidentifiable);
    const std::string msg = e.what();
    EXPECT_TRUE(msg.find("(0.000, 0.000, 1.000)") != std::string::npos ||
                msg.find("(0.000, 0.000, -1.000)") != std::string::npos ||
                msg.find("(-0.000, -0.000, 1.000)") != std::string::npos ||
                msg.find("(-0.000, -0.000, -1.000)") != std::string::npos)
        << msg;
  }
  std::vector<Eigen::Isometry3d> same(5, poses[0]);
  for (int i = 0; i < 5; ++i) same[static_cast<std::size_t>(i)].translation().x() += i;
  try {
    (void)calibrate_pivot(same);
    FAIL() << "expected kUnidentifiable";
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kUnidentifiable);
    EXPECT_NE(std::string(e.what()).find("does not vary"), std::string::npos) << e.what();
  }
}

TEST(PivotCalibration, TooFewPoses) {
  const auto two = pivot_poses(1, 2, {0, 0, 100}, {0, 0, 0}, 0.0, 30.0);
  EXPECT_THROW((void)calibrate_pivot(two), CalibError);
}

}  // namespace
}  // namespace cellbench::calib
