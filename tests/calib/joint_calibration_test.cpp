#include "cellbench/calib/joint_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/calib/tool_calibration.hpp"
#include "synthetic_cell.hpp"

namespace cellbench::calib {
namespace {

using test::make_tool_cell;
using test::ToolCell;

double rotation_error_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
}

TEST(JointCalibration, ExactDataMatchesTheKnownBaseToolSolve) {
  const ToolCell c = make_tool_cell({.seed = 21, .n = 20, .noise_mm = 0.0});
  const JointCalibrationResult j = calibrate_joint(c.T_robot_flange, c.p_tracker_mm);
  const ToolCalibrationResult t =
      calibrate_tool(c.T_robot_flange, c.p_tracker_mm, c.T_tracker_robot);
  EXPECT_LT((j.p_flange_tool_mm - t.p_flange_tool_mm).norm(), 1e-7);
  EXPECT_LT((j.p_flange_tool_mm - c.p_flange_tool_mm).norm(), 1e-7);
  EXPECT_LT(rotation_error_rad(j.T_tracker_robot, c.T_tracker_robot), 1e-10);
  EXPECT_LT((j.T_tracker_robot.translation() - c.T_tracker_robot.translation()).norm(), 1e-7);
  EXPECT_LT(j.rms_mm, 1e-7);
}

TEST(JointCalibration, RecoversBaseAndToolWithinTheirPredictedStd) {
  // sigma = 0.05 mm per axis (the reference simulation's 50 um), 40 poses. Each parameter must lie
  // within 5 of its predicted standard deviations sigma_hat sqrt((J^T J)^-1)_kk, and those must
  // be of the size the reference simulation reports (~7 um per tool axis, bound 30 um).
  const double sigma = 0.05;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const ToolCell c = make_tool_cell({.seed = seed, .n = 40, .noise_mm = sigma});
    const JointCalibrationResult j = calibrate_joint(c.T_robot_flange, c.p_tracker_mm);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(j.p_flange_tool_mm(k) - c.p_flange_tool_mm(k)),
                5.0 * j.std_p_flange_tool_mm(k))
          << "seed " << seed << " axis " << k;
      EXPECT_LT(std::abs(j.T_tracker_robot.translation()(k) - c.T_tracker_robot.translation()(k)),
                5.0 * j.std_translation_mm(k))
          << "seed " << seed << " axis " << k;
      EXPECT_LT(j.std_p_flange_tool_mm(k), 0.03);
    }
    const Eigen::AngleAxisd dR(j.T_tracker_robot.linear() * c.T_tracker_robot.linear().transpose());
    const Eigen::Vector3d d = dR.angle() * dR.axis();
    for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(d(k)), 5.0 * j.std_rotation_rad(k));
    // sigma_hat from 3N - 9 = 111 dof: within 30 %.
    EXPECT_NEAR(j.sigma_mm, sigma, 0.3 * sigma);
    EXPECT_GT(j.relative_singular_value, 1e-3);
    EXPECT_LT(j.iterations, 20);
    // At the optimum the tool is the best tool for the fitted base.
    const ToolCalibrationResult t =
        calibrate_tool(c.T_robot_flange, c.p_tracker_mm, j.T_tracker_robot);
    EXPECT_LT((t.p_flange_tool_mm - j.p_flange_tool_mm).norm(), 1e-8);
  }
}

TEST(JointCalibration, WeightsActLikeRepeatedPoses) {
  const ToolCell c = make_tool_cell({.seed = 4, .n = 12, .noise_mm = 0.05});
  Eigen::VectorXd w = Eigen::VectorXd::Ones(12);
  w(2) = 2.0;
  std::vector<Eigen::Isometry3d> poses = c.T_robot_flange;
  poses.push_back(c.T_robot_flange[2]);
  Eigen::Matrix3Xd y(3, 13);
  y << c.p_tracker_mm, c.p_tracker_mm.col(2);
  const JointCalibrationResult a = calibrate_joint(c.T_robot_flange, c.p_tracker_mm, w);
  const JointCalibrationResult b = calibrate_joint(poses, y);
  EXPECT_LT((a.p_flange_tool_mm - b.p_flange_tool_mm).norm(), 1e-8);
  EXPECT_LT((a.T_tracker_robot.matrix() - b.T_tracker_robot.matrix()).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(JointCalibration, PureTranslationsAreUnidentifiable) {
  ToolCell c = make_tool_cell({.seed = 8, .n = 20, .noise_mm = 0.01});
  for (auto& F : c.T_robot_flange) F.linear() = rotation_from_kuka_abc_deg(10, 20, 170);
  try {
    (void)calibrate_joint(c.T_robot_flange, c.p_tracker_mm);
    FAIL() << "expected kUnidentifiable";
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kUnidentifiable);
    EXPECT_NE(std::string(e.what()).find("pure translations"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 undetermined directions"), std::string::npos)
        << e.what();
  }
}

TEST(JointCalibration, RotationsAboutOneFlangeAxisAreUnidentifiable) {
  // Every pose = a fixed orientation times a rotation about the flange's own axis a.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const Eigen::Vector3d a = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const Eigen::Matrix3d R0 = rotation_from_kuka_abc_deg(0, 0, 180);
  const ToolCell base = make_tool_cell({.seed = 9, .n = 1});
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Matrix3Xd y(3, 25);
  for (int i = 0; i < 25; ++i) {
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    F.linear() = R0 * Eigen::AngleAxisd(2.0 * uni(rng), a).toRotationMatrix();
    F.translation() =
        Eigen::Vector3d(1000, 0, 1000) + 300.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    poses.push_back(F);
    y.col(i) = base.T_tracker_robot * (F * base.p_flange_tool_mm);
  }
  try {
    (void)calibrate_joint(poses, y);
    FAIL() << "expected kUnidentifiable";
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kUnidentifiable);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("along flange axis"), std::string::npos) << msg;
    // The named axis is +-a, printed with 3 decimals.
    auto text = [](const Eigen::Vector3d& v) {
      std::ostringstream s;
      s.precision(3);
      s << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
      return s.str();
    };
    const std::string plus = text(a);
    const std::string minus = text(-a);
    EXPECT_TRUE(msg.find(plus) != std::string::npos || msg.find(minus) != std::string::npos) << msg;
  }
}

TEST(JointCalibration, TooFewOrBadPosesAreRejected) {
  const ToolCell c = make_tool_cell({.seed = 1, .n = 3});
  try {
    (void)calibrate_joint(c.T_robot_flange, c.p_tracker_mm);
    FAIL();
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kInvalidInput);
    EXPECT_NE(std::string(e.what()).find("at least 4 poses"), std::string::npos);
  }
  const ToolCell d = make_tool_cell({.seed = 1, .n = 6});
  Eigen::VectorXd w = Eigen::VectorXd::Ones(6);
  w(3) = -1;
  EXPECT_THROW((void)calibrate_joint(d.T_robot_flange, d.p_tracker_mm, w), CalibError);
}

}  // namespace
}  // namespace cellbench::calib
