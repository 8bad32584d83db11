#include "cellbench/calib/kuka_abc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace cellbench::calib {
namespace {

TEST(KukaAbc, SingleAnglesAreRotationsAboutZYX) {
  // A = 90: x -> y (about Z).
  EXPECT_LT(
      (rotation_from_kuka_abc_deg(90, 0, 0) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY())
          .norm(),
      1e-12);
  // B = 90: z -> x (about Y).
  EXPECT_LT(
      (rotation_from_kuka_abc_deg(0, 90, 0) * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX())
          .norm(),
      1e-12);
  // C = 90: y -> z (about X).
  EXPECT_LT(
      (rotation_from_kuka_abc_deg(0, 0, 90) * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ())
          .norm(),
      1e-12);
}

TEST(KukaAbc, OrderIsRzRyRx) {
  const double a = 0.3, b = -0.7, c = 1.1;  // rad
  Eigen::Matrix3d Rz, Ry, Rx;
  Rz << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  Ry << std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b);
  Rx << 1, 0, 0, 0, std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c);
  const double k = 180.0 / M_PI;
  EXPECT_LT((rotation_from_kuka_abc_deg(a * k, b * k, c * k) - Rz * Ry * Rx).cwiseAbs().maxCoeff(),
            1e-12);
}

TEST(KukaAbc, RoundTripsAwayFromTheSingularity) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ac(-179.9, 179.9);
  std::uniform_real_distribution<double> bd(-89.0, 89.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d abc(ac(rng), bd(rng), ac(rng));
    const Eigen::Vector3d back =
        kuka_abc_deg_from_rotation(rotation_from_kuka_abc_deg(abc.x(), abc.y(), abc.z()));
    EXPECT_LT((back - abc).cwiseAbs().maxCoeff(), 1e-9) << abc.transpose();
  }
}

TEST(KukaAbc, GimbalLockGivesTheSameRotation) {
  for (double b : {90.0, -90.0}) {
    const Eigen::Matrix3d R = rotation_from_kuka_abc_deg(40.0, b, 25.0);
    const Eigen::Vector3d abc = kuka_abc_deg_from_rotation(R);
    EXPECT_NEAR(abc.y(), b, 1e-6);
    EXPECT_EQ(abc.z(), 0.0);
    EXPECT_LT((rotation_from_kuka_abc_deg(abc.x(), abc.y(), abc.z()) - R).cwiseAbs().maxCoeff(),
              1e-9);
  }
}

TEST(KukaAbc, PoseCarriesTheTranslation) {
  const Eigen::Isometry3d T = pose_from_kuka_xyzabc(100, -200, 300, 0, 180, 0);
  EXPECT_EQ(T.translation(), Eigen::Vector3d(100, -200, 300));
  EXPECT_LT((T * Eigen::Vector3d(0, 0, 10) - Eigen::Vector3d(100, -200, 290)).norm(), 1e-12);
}

}  // namespace
}  // namespace cellbench::calib
