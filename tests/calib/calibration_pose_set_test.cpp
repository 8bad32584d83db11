#include "cellbench/calib/calibration_pose_set.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/joint_calibration.hpp"
#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/sim_krc/kr16_kinematics.hpp"

namespace cellbench::calib {
namespace {

// The simulated cell (config/sim.json): cube centre, side, nominal tool.
const Eigen::Vector3d kSimCentre(1200.0, 0.0, 1000.0);
constexpr double kSimSide = 500.0;
const Eigen::Vector3d kSimTool(0.0, 0.0, 150.0);

Eigen::Matrix3d nominal() { return rotation_from_kuka_abc_deg(0.0, -45.0, 180.0); }

Eigen::Vector3d flange_position(const Eigen::Isometry3d& mp_pose, const Eigen::Vector3d& tool) {
  return mp_pose.translation() - mp_pose.linear() * tool;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / 3.14159265358979323846;
}

TEST(CalibrationPoseSet, DeterministicPerSeedAndDifferentAcrossSeeds) {
  const auto a = calibration_pose_set(kSimCentre, kSimSide, nominal(), {.seed = 7});
  const auto b = calibration_pose_set(kSimCentre, kSimSide, nominal(), {.seed = 7});
  const auto c = calibration_pose_set(kSimCentre, kSimSide, nominal(), {.seed = 8});
  ASSERT_EQ(a.size(), 24U);
  ASSERT_EQ(b.size(), a.size());
  double diff_c = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].matrix(), b[i].matrix()) << "pose " << i;
    diff_c += (a[i].translation() - c[i].translation()).norm();
  }
  EXPECT_GT(diff_c, 100.0);
}

TEST(CalibrationPoseSet, PositionsInsideTheMarginAndEveryOctantVisited) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const CalibrationPoseSetOptions opt{.count = 30, .margin_fraction = 0.15, .seed = seed};
    const auto poses = calibration_pose_set(kSimCentre, kSimSide, nominal(), opt);
    ASSERT_EQ(poses.size(), 30U);
    const double limit = 0.5 * kSimSide - 0.15 * kSimSide;
    std::array<int, 8> octants{};
    for (const auto& T : poses) {
      const Eigen::Vector3d d = T.translation() - kSimCentre;
      EXPECT_LE(d.cwiseAbs().maxCoeff(), limit + 1e-9) << "seed " << seed;
      const int o = (d.x() > 0 ? 1 : 0) + (d.y() > 0 ? 2 : 0) + (d.z() > 0 ? 4 : 0);
      ++octants[static_cast<std::size_t>(o)];
      EXPECT_NEAR((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0,
                  1e-12);
    }
    for (int k = 0; k < 8; ++k) EXPECT_GE(octants[static_cast<std::size_t>(k)], 3) << k;
  }
}

TEST(CalibrationPoseSet, OrientationsWithinTheTiltAndTwistBoundsAndVaried) {
  const CalibrationPoseSetOptions opt{.count = 24, .tilt_deg = 15.0, .twist_deg = 30.0};
  const auto poses = calibration_pose_set(kSimCentre, kSimSide, nominal(), opt);
  const double bound = std::sqrt(15.0 * 15.0 * 2 + 30.0 * 30.0);  // |Rx Ry Rz| <= sum of angles
  double max_angle = 0.0;
  for (const auto& T : poses) {
    const double a = angle_deg(nominal(), T.linear());
    EXPECT_LE(a, 15.0 + 15.0 + 30.0);
    max_angle = std::max(max_angle, a);
  }
  EXPECT_GT(max_angle, 0.5 * bound);
}

// calibrate_joint on the generated set with synthetic data: identifiable, and the known base +
// tool is recovered within 5 of the solve's predicted standard deviations (noise 0.02 mm).
TEST(CalibrationPoseSet, JointCalibrationIsIdentifiableAndRecoversBaseAndTool) {
  const double sigma = 0.02;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto poses = calibration_pose_set(kSimCentre, kSimSide, nominal(), {.seed = seed});
    Eigen::Isometry3d T_tracker_robot = Eigen::Isometry3d::Identity();
    T_tracker_robot.linear() = rotation_from_kuka_abc_deg(110.0, -20.0, 35.0);
    T_tracker_robot.translation() = Eigen::Vector3d(-500.0, 2500.0, 300.0);
    const Eigen::Vector3d tool(3.0, -2.0, 152.0);  // true marker offset vs the nominal kSimTool
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, sigma);
    std::vector<Eigen::Isometry3d> flanges;
    Eigen::Matrix3Xd p_tracker(3, static_cast<Eigen::Index>(poses.size()));
    for (std::size_t i = 0; i < poses.size(); ++i) {
      Eigen::Isometry3d F = poses[i];
      F.translation() = flange_position(poses[i], kSimTool);
      flanges.push_back(F);
      p_tracker.col(static_cast<Eigen::Index>(i)) =
          T_tracker_robot * (F * tool) + Eigen::Vector3d(g(rng), g(rng), g(rng));
    }
    const JointCalibrationResult r = calibrate_joint(flanges, p_tracker);
    EXPECT_GT(r.relative_singular_value, 1e-3) << "seed " << seed;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.p_flange_tool_mm(k), tool(k), 5.0 * r.std_p_flange_tool_mm(k) + 1e-9);
      EXPECT_NEAR(r.T_tracker_robot.translation()(k), T_tracker_robot.translation()(k),
                  5.0 * r.std_translation_mm(k) + 1e-9);
    }
    EXPECT_LT(angle_deg(r.T_tracker_robot.linear(), T_tracker_robot.linear()) * 3.14159 / 180.0,
              5.0 * r.std_rotation_rad.norm());
    // The predicted std is small for this set: the tool to better than 0.05 mm per axis.
    EXPECT_LT(r.std_p_flange_tool_mm.maxCoeff(), 0.05);
  }
}

// The default set at the simulated cube is reachable by the simulated KR16 with the flange 45 deg
// forward of straight down (straight down leaves the far top corners out of reach).
TEST(CalibrationPoseSet, DefaultSetAtTheSimCubeIsReachableBySimKr16) {
  const sim_krc::Kr16Kinematics kin(sim_krc::Kr16Parameters::nominal());
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto poses = calibration_pose_set(kSimCentre, kSimSide, nominal(), {.seed = seed});
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Vector3d f = flange_position(poses[i], kSimTool);
      const Eigen::Vector3d abc = kuka_abc_deg_from_rotation(poses[i].linear());
      const kuka::KukaPose target{f.x(), f.y(), f.z(), abc.x(), abc.y(), abc.z()};
      EXPECT_TRUE(kin.inverse(target, {0, -90, 90, 0, 90, 0}).has_value())
          << "seed " << seed << " pose " << i << " flange " << f.transpose() << " abc "
          << abc.transpose();
    }
  }
}

TEST(CalibrationPoseSet, RejectsBadInput) {
  const auto kind = [](auto&& f) {
    try {
      f();
    } catch (const CalibError& e) {
      return e.kind();
    }
    return CalibErrorKind::kNotConverged;
  };
  const Eigen::Matrix3d R = nominal();
  EXPECT_EQ(kind([&] { (void)calibration_pose_set(kSimCentre, kSimSide, R, {.count = 5}); }),
            CalibErrorKind::kInvalidInput);
  EXPECT_EQ(kind([&] { (void)calibration_pose_set(kSimCentre, 0.0, R); }),
            CalibErrorKind::kInvalidInput);
  EXPECT_EQ(kind([&] { (void)calibration_pose_set(kSimCentre, NAN, R); }),
            CalibErrorKind::kInvalidInput);
  EXPECT_EQ(kind([&] { (void)calibration_pose_set(Eigen::Vector3d(NAN, 0, 0), kSimSide, R); }),
            CalibErrorKind::kInvalidInput);
  EXPECT_EQ(kind([&] { (void)calibration_pose_set(kSimCentre, kSimSide, 2.0 * R); }),
            CalibErrorKind::kInvalidInput);
  EXPECT_EQ(kind([&] { (void)calibration_pose_set(kSimCentre, kSimSide, R, {.tilt_deg = 0.0}); }),
            CalibErrorKind::kInvalidInput);
  EXPECT_EQ(
      kind([&] { (void)calibration_pose_set(kSimCentre, kSimSide, R, {.margin_fraction = 0.5}); }),
      CalibErrorKind::kInvalidInput);
  try {
    (void)calibration_pose_set(kSimCentre, kSimSide, R, {.count = 3});
    FAIL();
  } catch (const CalibError& e) {
    EXPECT_NE(std::string(e.what()).find("count 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cellbench::calib
