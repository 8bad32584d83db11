#include "cellbench/calib/tool_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cellbench/calib/calib_error.hpp"
#include "synthetic_cell.hpp"

namespace cellbench::calib {
namespace {

using test::make_tool_cell;
using test::ToolCell;
using test::ToolCellSpec;

TEST(ToolCalibration, ExactDataGivesTheExactTool) {
  const ToolCell c = make_tool_cell({.seed = 3, .n = 10, .noise_mm = 0.0});
  const ToolCalibrationResult r =
      calibrate_tool(c.T_robot_flange, c.p_tracker_mm, c.T_tracker_robot);
  EXPECT_LT((r.p_flange_tool_mm - c.p_flange_tool_mm).norm(), 1e-9);
  EXPECT_LT(r.rms_mm, 1e-9);
  EXPECT_FALSE(r.R_flange_tool.has_value());
}

TEST(ToolCalibration, RecoversTheToolWithinTheNoiseBound) {
  // sigma = 0.05 mm per axis, N = 40: each component of t has std sigma / sqrt(N) = 7.9 um; the
  // bound is 5 of those (a false failure chance below 1e-5 per component).
  const double sigma = 0.05;
  const int n = 40;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const ToolCell c = make_tool_cell({.seed = seed, .n = n, .noise_mm = sigma});
    const ToolCalibrationResult r =
        calibrate_tool(c.T_robot_flange, c.p_tracker_mm, c.T_tracker_robot);
    const double bound = 5.0 * sigma / std::sqrt(n);
    EXPECT_LT((r.p_flange_tool_mm - c.p_flange_tool_mm).cwiseAbs().maxCoeff(), bound) << seed;
    // RMS of 3-D residuals with 3 fitted parameters: sigma sqrt(3 - 3/N); sigma_mm estimates sigma
    // (within 30 % for 117 dof).
    EXPECT_NEAR(r.sigma_mm, sigma, 0.3 * sigma);
    EXPECT_NEAR(r.std_p_flange_tool_mm.x(), sigma / std::sqrt(n), 0.3 * sigma / std::sqrt(n));
    ASSERT_EQ(r.residuals_mm.size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(r.residuals_mm[7], r.residual_vectors_mm[7].norm(), 1e-12);
    EXPECT_GE(r.max_mm, r.rms_mm);
  }
}

TEST(ToolCalibration, SixDofTargetAlsoGivesTheToolRotation) {
  ToolCell c = make_tool_cell({.seed = 11, .n = 30, .noise_mm = 0.05});
  // Perturb each orientation by ~0.05 deg of rotation noise.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.05 * M_PI / 180.0 / std::sqrt(3.0));
  for (auto& q : c.q_tracker_target) {
    const Eigen::Vector3d w(g(rng), g(rng), g(rng));
    q = Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())) * q;
  }
  const ToolCalibrationResult r =
      calibrate_tool_6dof(c.T_robot_flange, c.p_tracker_mm, c.q_tracker_target, c.T_tracker_robot);
  ASSERT_TRUE(r.R_flange_tool.has_value());
  // Mean of 30 rotations with 0.05 deg RMS noise: error ~0.01 deg; bound 0.05 deg.
  const double err_deg =
      Eigen::AngleAxisd(r.R_flange_tool->transpose() * c.R_flange_tool).angle() * 180.0 / M_PI;
  EXPECT_LT(err_deg, 0.05);
  ASSERT_EQ(r.rotation_residuals_deg.size(), 30U);
  for (double d : r.rotation_residuals_deg) EXPECT_LT(d, 0.3);
}

TEST(ToolCalibration, BadInputIsRejected) {
  const ToolCell c = make_tool_cell({.seed = 1, .n = 5});
  const Eigen::Matrix3Xd four = c.p_tracker_mm.leftCols(4);
  try {
    (void)calibrate_tool(c.T_robot_flange, four, c.T_tracker_robot);
    FAIL() << "expected CalibError";
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kInvalidInput);
    EXPECT_NE(std::string(e.what()).find("mismatched"), std::string::npos);
  }
  Eigen::Matrix3Xd nan = c.p_tracker_mm;
  nan(1, 2) = std::nan("");
  EXPECT_THROW((void)calibrate_tool(c.T_robot_flange, nan, c.T_tracker_robot), CalibError);
  std::vector<Eigen::Isometry3d> bad = c.T_robot_flange;
  bad[1].linear() *= 1.01;  // not a rotation
  EXPECT_THROW((void)calibrate_tool(bad, c.p_tracker_mm, c.T_tracker_robot), CalibError);
  std::vector<Eigen::Quaterniond> q = c.q_tracker_target;
  q[0].coeffs() *= 2.0;
  EXPECT_THROW((void)calibrate_tool_6dof(c.T_robot_flange, c.p_tracker_mm, q, c.T_tracker_robot),
               CalibError);
}

}  // namespace
}  // namespace cellbench::calib
