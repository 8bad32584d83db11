#include "cellbench/iso9283/orientation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace cellbench::iso9283 {
namespace {

TEST(Orientation, KukaAbcIsRzRyRx) {
  // A = 90: Rz(90) maps x to y.
  EXPECT_TRUE((rotation_from_kuka_abc_deg(Eigen::Vector3d(90, 0, 0)) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // B = 90: Ry(90) maps z to x; C = 90: Rx(90) maps y to z.
  EXPECT_TRUE((rotation_from_kuka_abc_deg(Eigen::Vector3d(0, 90, 0)) * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE((rotation_from_kuka_abc_deg(Eigen::Vector3d(0, 0, 90)) * Eigen::Vector3d::UnitY())
                  .isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  // Order: Rz(A) Ry(B) Rx(C), i.e. C is applied first.
  const Eigen::Matrix3d R = rotation_from_kuka_abc_deg(Eigen::Vector3d(90, 0, 90));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(Orientation, AbcRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> a(-179, 179);
  std::uniform_real_distribution<double> b(-89, 89);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d abc(a(rng), b(rng), a(rng));
    EXPECT_TRUE(kuka_abc_deg_from_rotation(rotation_from_kuka_abc_deg(abc)).isApprox(abc, 1e-9))
        << abc.transpose();
  }
}

TEST(Orientation, DeviationIsTheRotationVectorAboutBaseAxes) {
  const Eigen::Matrix3d cmd = rotation_from_kuka_abc_deg(Eigen::Vector3d(20, 30, 40));
  const Eigen::Matrix3d err =
      Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d d = orientation_deviation_deg(err * cmd, cmd);
  EXPECT_TRUE(d.isApprox(Eigen::Vector3d(0.5, 0, 0), 1e-9)) << d.transpose();
  // Tool frame: the same error expressed in the commanded tool axes is R_cmd^T * (0.5, 0, 0).
  const Eigen::Vector3d dt = orientation_deviation_deg(err * cmd, cmd, OrientationFrame::kTool);
  EXPECT_TRUE(dt.isApprox(cmd.transpose() * Eigen::Vector3d(0.5, 0, 0), 1e-9)) << dt.transpose();
}

TEST(Orientation, WrapAroundIsHandled) {
  // Command A = 179, attained A = -179: a 2 deg rotation about base Z, not -358.
  const Eigen::Vector3d d =
      orientation_deviation_deg(rotation_from_kuka_abc_deg(Eigen::Vector3d(-179, 0, 0)),
                                rotation_from_kuka_abc_deg(Eigen::Vector3d(179, 0, 0)));
  EXPECT_TRUE(d.isApprox(Eigen::Vector3d(0, 0, 2), 1e-9)) << d.transpose();
  EXPECT_NE(describe(OrientationFrame::kBase).find("base"), std::string::npos);
  EXPECT_NE(describe(OrientationFrame::kTool).find("tool"), std::string::npos);
}

}  // namespace
}  // namespace cellbench::iso9283
