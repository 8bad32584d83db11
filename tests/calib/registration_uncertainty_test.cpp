#include "cellbench/calib/registration_uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/point_registration.hpp"

namespace cellbench::calib {
namespace {

struct Geometry {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xd x;
};

// An anisotropic fiducial cloud (600 x 300 x 150 mm) so the three principal axes differ.
Geometry make_geometry(int n) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Geometry g;
  g.T.linear() = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized().toRotationMatrix();
  g.T.translation() = Eigen::Vector3d(1200, -400, 2000);
  g.x.resize(3, n);
  for (int i = 0; i < n; ++i) {
    g.x.col(i) = Eigen::Vector3d(1000, 0, 800) +
                 Eigen::Vector3d(300 * uni(rng), 150 * uni(rng), 75 * uni(rng));
  }
  return g;
}

TEST(RegistrationUncertainty, PredictionAgreesWithMonteCarloWithin20Percent) {
  // Fixed robot points, 2000 trials of isotropic tracker noise sigma = 0.05 mm. The Monte-Carlo
  // estimate of a variance from 2000 trials has a relative std of sqrt(2/2000) = 3 %, so 20 %
  // tolerates the first-order approximation with a wide margin.
  const int n = 30;
  const double sigma = 0.05;
  const Geometry g = make_geometry(n);
  const RegistrationCovariance cov = registration_covariance(g.x, g.T, sigma);
  const Eigen::Vector3d target(1000 + 600, 300, 800 + 200);  // outside the cloud
  const Eigen::Matrix3Xd targets = target;
  const double tre_pred = predicted_tre_mm(g.x, std::sqrt(3.0) * sigma, targets)[0];
  const Eigen::Matrix3d target_cov_pred = mapped_point_covariance(cov, g.T, target);
  // eq. 46 and the full propagation are the same first-order quantity.
  EXPECT_NEAR(std::sqrt(target_cov_pred.trace()), tre_pred, 0.02 * tre_pred);

  std::mt19937_64 rng(2024);
  std::normal_distribution<double> gauss(0.0, sigma);
  const int trials = 2000;
  Eigen::Matrix<double, 6, 6> mc = Eigen::Matrix<double, 6, 6>::Zero();
  double tre2 = 0.0;
  for (int k = 0; k < trials; ++k) {
    Eigen::Matrix3Xd y(3, n);
    for (int i = 0; i < n; ++i) {
      y.col(i) =
          g.T * Eigen::Vector3d(g.x.col(i)) + Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    }
    const RigidEstimate e = estimate_rigid_transform(g.x, y);
    const Eigen::AngleAxisd d(e.T_tracker_robot.linear() * g.T.linear().transpose());
    Eigen::Matrix<double, 6, 1> v;
    v << d.angle() * d.axis(), e.T_tracker_robot.translation() - g.T.translation();
    mc += v * v.transpose();
    tre2 += (e.T_tracker_robot * target - g.T * target).squaredNorm();
  }
  mc /= trials;
  const double tre_mc = std::sqrt(tre2 / trials);
  EXPECT_NEAR(tre_mc, tre_pred, 0.2 * tre_pred);
  for (int k = 0; k < 6; ++k) {
    const double pred = std::sqrt(cov.covariance(k, k));
    const double got = std::sqrt(mc(k, k));
    EXPECT_NEAR(got, pred, 0.2 * pred) << "parameter " << k;
  }
  // The centroid's error is sigma / sqrt(N) per axis.
  EXPECT_NEAR(std::sqrt(cov.centroid_mm2(0, 0)), sigma / std::sqrt(n), 1e-12);
}

TEST(RegistrationUncertainty, TreGrowsAwayFromTheFiducials) {
  const Geometry g = make_geometry(20);
  Eigen::Matrix3Xd t(3, 3);
  t << 1000, 1500, 3000, 0, 0, 0, 800, 800, 800;
  const std::vector<double> tre = predicted_tre_mm(g.x, 0.1, t);
  ASSERT_EQ(tre.size(), 3U);
  // At the centroid TRE = FLE / sqrt(N) up to the small centroid offset.
  EXPECT_NEAR(tre[0], 0.1 / std::sqrt(20.0), 0.01);
  EXPECT_LT(tre[0], tre[1]);
  EXPECT_LT(tre[1], tre[2]);
}

TEST(RegistrationUncertainty, SigmaFromResidualsAndHeldOut) {
  EXPECT_NEAR(sigma_from_residuals_mm(3.0 * 10 - 6.0, 10), 1.0, 1e-12);
  const Geometry g = make_geometry(10);
  Eigen::Matrix3Xd y = g.T * g.x;
  y(0, 3) += 3.0;
  y(1, 4) -= 4.0;
  const HoldOutValidation v = validate_held_out(g.T, g.x, y);
  ASSERT_EQ(v.errors_mm.size(), 10U);
  EXPECT_NEAR(v.errors_mm[3], 3.0, 1e-9);
  EXPECT_NEAR(v.max_mm, 4.0, 1e-9);
  EXPECT_NEAR(v.rms_mm, std::sqrt(25.0 / 10.0), 1e-9);
  EXPECT_NEAR(v.mean_mm, 0.7, 1e-9);
  EXPECT_THROW((void)validate_held_out(g.T, g.x, y.leftCols(3)), CalibError);
}

TEST(RegistrationUncertainty, CollinearFiducialsAreDegenerate) {
  Eigen::Matrix3Xd x(3, 4);
  x << 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_THROW((void)predicted_tre_mm(x, 0.1, x), CalibError);
  EXPECT_THROW((void)registration_covariance(x, Eigen::Isometry3d::Identity(), 0.1), CalibError);
}

}  // namespace
}  // namespace cellbench::calib
