#include "cellbench/calib/online_registration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/drift_monitor.hpp"

namespace cellbench::calib {
namespace {

struct Stream {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xd x;
  Eigen::Matrix3Xd y;
};

Stream make_stream(std::uint64_t seed, int n, double sigma, const Eigen::Vector3d& centre) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Stream s;
  s.T.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  s.T.translation() = Eigen::Vector3d(2000, -1500, 3000);
  s.x.resize(3, n);
  s.y.resize(3, n);
  for (int i = 0; i < n; ++i) {
    s.x.col(i) = centre + 300.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    s.y.col(i) =
        s.T * Eigen::Vector3d(s.x.col(i)) + sigma * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  return s;
}

double max_diff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(OnlineRegistration, IncrementalEqualsBatch) {
  // Coordinates 5 m from the origin with 1 um noise: the Welford updates keep the batch answer.
  const Stream s = make_stream(1, 5000, 0.001, Eigen::Vector3d(5000, -4000, 3000));
  OnlineRegistration online;
  for (int i = 0; i < s.x.cols(); ++i) online.add(s.x.col(i), s.y.col(i));
  const RigidEstimate& e = online.solve();
  const RigidEstimate batch = estimate_rigid_transform(s.x, s.y);
  EXPECT_LT(max_diff(e.T_tracker_robot, batch.T_tracker_robot), 1e-9);
  // The eigenvalue SSE (sum|x'|^2 + sum|y'|^2 - 2 lambda_max) cancels ~1e9 mm^2 down to ~0.015
  // mm^2, so it is good to ~1e-14 of the scatter; compare with the explicit residual sum at that
  // level.
  const RegistrationResult explicit_fit = register_points(s.x, s.y);
  const double scale = 2.0 * online.moments().source_scatter.trace();
  EXPECT_NEAR(e.sse_mm2, explicit_fit.sse_mm2, 1e-14 * scale);
  EXPECT_EQ(e.n, 5000U);
}

TEST(OnlineRegistration, SlidingWindowEqualsBatchOfTheLastPairs) {
  const Stream s = make_stream(2, 3000, 0.05, Eigen::Vector3d(1000, 0, 900));
  OnlineRegistrationOptions o;
  o.window = 200;
  o.rebuild_every = 1000;  // exercise one rebuild in the run
  OnlineRegistration online(o);
  for (int i = 0; i < s.x.cols(); ++i) online.add(s.x.col(i), s.y.col(i));
  EXPECT_EQ(online.size(), 200U);
  const RigidEstimate& e = online.solve();
  const RigidEstimate batch = estimate_rigid_transform(s.x.rightCols(200), s.y.rightCols(200));
  EXPECT_LT(max_diff(e.T_tracker_robot, batch.T_tracker_robot), 1e-9);
  EXPECT_NEAR(e.sse_mm2, batch.sse_mm2, 1e-6 * batch.sse_mm2);
}

TEST(OnlineRegistration, ForgettingEqualsGeometricWeights) {
  const Stream s = make_stream(3, 400, 0.05, Eigen::Vector3d(1000, 0, 900));
  OnlineRegistrationOptions o;
  o.forgetting_factor = 0.98;
  OnlineRegistration online(o);
  Eigen::VectorXd w(s.x.cols());
  for (int i = 0; i < s.x.cols(); ++i) {
    online.add(s.x.col(i), s.y.col(i));
    w(i) = std::pow(0.98, static_cast<double>(s.x.cols() - 1 - i));
  }
  const RigidEstimate& e = online.solve();
  const RigidEstimate batch = estimate_rigid_transform(s.x, s.y, w);
  EXPECT_LT(max_diff(e.T_tracker_robot, batch.T_tracker_robot), 1e-9);
  EXPECT_NEAR(e.weight_sum, w.sum(), 1e-9);
}

TEST(OnlineRegistration, BadPairsLeaveTheAccumulatorUnchanged) {
  OnlineRegistration online;
  EXPECT_THROW(online.solve(), CalibError);
  online.add({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(online.add({std::nan(""), 0, 0}, {1, 1, 1}), CalibError);
  EXPECT_THROW(online.add({0, 0, 0}, {1, 1, 1}, 0.0), CalibError);
  EXPECT_EQ(online.size(), 1U);
  EXPECT_FALSE(online.innovation({0, 0, 0}, {0, 0, 0}).has_value());
  OnlineRegistrationOptions bad_lambda;
  bad_lambda.forgetting_factor = 1.5;
  EXPECT_THROW(OnlineRegistration{bad_lambda}, CalibError);
  OnlineRegistrationOptions both;
  both.forgetting_factor = 0.9;
  both.window = 10;
  EXPECT_THROW(OnlineRegistration{both}, CalibError);
}

TEST(OnlineRegistration, DriftTestFlagsAMovedTrackerButNotNoise) {
  // Fit on 300 pairs (sigma = 0.05 mm), then monitor 2000 fresh pairs from the same cell: d^2 is
  // chi-square(3), the CUSUM (slack 3, threshold 40) does not alarm. Then the tracker moves by
  // 0.25 mm (5 sigma): the mean d^2 rises to ~28 and the alarm comes within a few samples.
  const double sigma = 0.05;
  const Stream fit = make_stream(4, 300, sigma, Eigen::Vector3d(1000, 0, 900));
  OnlineRegistration online;
  for (int i = 0; i < fit.x.cols(); ++i) online.add(fit.x.col(i), fit.y.col(i));
  online.solve();

  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, sigma);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  DriftMonitor monitor;
  double mean_d2 = 0.0;
  const int quiet = 2000;
  for (int k = 0; k < quiet; ++k) {
    const Eigen::Vector3d x =
        Eigen::Vector3d(1000, 0, 900) + 300.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    const Eigen::Vector3d y = fit.T * x + Eigen::Vector3d(g(rng), g(rng), g(rng));
    const auto inn = online.innovation(x, y);
    ASSERT_TRUE(inn.has_value());
    mean_d2 += inn->d2 / quiet;
    EXPECT_FALSE(monitor.update(inn->d2)) << "false alarm at sample " << k;
  }
  // E[d^2] = 3 (with sigma estimated from 894 dof: within 10 %).
  EXPECT_NEAR(mean_d2, 3.0, 0.3);

  Eigen::Isometry3d moved = fit.T;
  moved.translation() += Eigen::Vector3d(0.25, 0.0, 0.0);
  int alarm_after = -1;
  for (int k = 0; k < 100 && alarm_after < 0; ++k) {
    const Eigen::Vector3d x =
        Eigen::Vector3d(1000, 0, 900) + 300.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    const Eigen::Vector3d y = moved * x + Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (monitor.update(online.innovation(x, y)->d2)) alarm_after = k + 1;
  }
  ASSERT_GT(alarm_after, 0) << "drift not detected";
  EXPECT_LE(alarm_after, 10);
  EXPECT_EQ(monitor.alarm_at(), static_cast<std::size_t>(quiet + alarm_after));
  monitor.reset();
  EXPECT_FALSE(monitor.alarm());
}

TEST(DriftMonitor, OneOutlierDoesNotAlarmButARunDoes) {
  DriftMonitor m;
  EXPECT_FALSE(m.update(40.0));  // one reflection
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(m.update(1.0));
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(m.update(12.0));
  EXPECT_TRUE(m.update(12.0));  // fifth consecutive exceedance of the 99 % point
}

}  // namespace
}  // namespace cellbench::calib
