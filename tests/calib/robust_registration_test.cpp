#include "cellbench/calib/robust_registration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/registration_uncertainty.hpp"

namespace cellbench::calib {
namespace {

struct OutlierCell {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xd x;
  Eigen::Matrix3Xd y;
  std::set<std::size_t> outliers;
};

// n pairs, sigma per axis; a fraction of the tracker points displaced by 5..50 mm in a random
// direction (mis-associated sample, reflection).
OutlierCell make_cell(std::uint64_t seed, int n, double sigma, double outlier_fraction) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> mag(5.0, 50.0);
  OutlierCell c;
  c.T.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  c.T.translation() = Eigen::Vector3d(1500, -800, 2500);
  c.x.resize(3, n);
  c.y.resize(3, n);
  std::vector<std::size_t> idx(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::shuffle(idx.begin(), idx.end(), rng);
  const auto n_out = static_cast<std::size_t>(std::round(outlier_fraction * n));
  c.outliers.insert(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n_out));
  for (int i = 0; i < n; ++i) {
    c.x.col(i) =
        Eigen::Vector3d(1000, 0, 900) + 400.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    c.y.col(i) =
        c.T * Eigen::Vector3d(c.x.col(i)) + sigma * Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (c.outliers.count(static_cast<std::size_t>(i))) {
      c.y.col(i) += mag(rng) * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    }
  }
  return c;
}

// Largest error of T against the truth over the cube corners (robot frame, mm).
double corner_error_mm(const Eigen::Isometry3d& T, const Eigen::Isometry3d& truth) {
  double worst = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p =
        Eigen::Vector3d(1000, 0, 900) +
        400.0 * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    worst = std::max(worst, (T * p - truth * p).norm());
  }
  return worst;
}

class RobustWithOutliers : public ::testing::TestWithParam<RobustLoss> {};

TEST_P(RobustWithOutliers, KeepsItsAccuracyWhereThePlainFitFails) {
  // sigma = 0.05 mm, 100 pairs, 20 % gross outliers (5..50 mm). With 80 inliers, the expected
  // corner TRE is FLE/sqrt(80) sqrt(1 + ...) ~ 0.02 mm (Fitzpatrick eq. 46): the robust fit must
  // stay within 3x that prediction; the plain fit must be off by more than 10x (it is pulled by
  // ~20 mm * 20 % / sqrt... several tenths of a mm).
  const double sigma = 0.05;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const OutlierCell c = make_cell(seed, 100, sigma, 0.2);
    Eigen::Matrix3Xd xin(3, 80);
    int k = 0;
    for (int i = 0; i < 100; ++i) {
      if (!c.outliers.count(static_cast<std::size_t>(i))) xin.col(k++) = c.x.col(i);
    }
    const std::vector<double> tre =
        predicted_tre_mm(xin, std::sqrt(3.0) * sigma,
                         (Eigen::Matrix3Xd(3, 1) << 1400, 400, 1300).finished());  // a cube corner
    const double bound = 3.0 * tre[0];

    const RegistrationResult plain = register_points(c.x, c.y);
    EXPECT_GT(corner_error_mm(plain.T_tracker_robot, c.T), 10.0 * tre[0]) << "seed " << seed;

    RobustRegistrationOptions o;
    o.loss = GetParam();
    o.seed = seed;
    const RobustRegistrationResult r = register_points_robust(c.x, c.y, o);
    EXPECT_LT(corner_error_mm(r.T_tracker_robot, c.T), bound) << "seed " << seed;
    // Every gross outlier (>= 5 mm = 100 sigma) is rejected, with its reason; at most 2 of the 80
    // inliers fall beyond the 4.03 sigma cut (expected 0.08).
    std::set<std::size_t> rejected;
    for (const RejectedPair& p : r.rejected) {
      rejected.insert(p.index);
      EXPECT_NE(p.reason.find("sigma cut"), std::string::npos) << p.reason;
      EXPECT_GT(p.sigmas, o.reject_sigmas);
    }
    for (std::size_t i : c.outliers) EXPECT_TRUE(rejected.count(i)) << "outlier " << i << " kept";
    EXPECT_LE(rejected.size(), c.outliers.size() + 2);
    EXPECT_NEAR(r.sigma_mm, sigma, 0.3 * sigma);
    EXPECT_EQ(r.n, 100 - rejected.size());
    EXPECT_EQ(r.residuals_mm.size(), 100U);
    EXPECT_EQ(r.weights.size(), 100U);
    for (std::size_t i : rejected) EXPECT_EQ(r.weights[i], 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Losses, RobustWithOutliers,
                         ::testing::Values(RobustLoss::kHuber, RobustLoss::kTukey));

TEST(RobustRegistration, CleanDataMatchesThePlainFit) {
  const OutlierCell c = make_cell(9, 60, 0.05, 0.0);
  const RegistrationResult plain = register_points(c.x, c.y);
  const RobustRegistrationResult r = register_points_robust(c.x, c.y);
  EXPECT_LE(r.rejected.size(), 1U);  // P(one of 60 beyond 4.03 sigma) ~ 6 %
  EXPECT_LT(corner_error_mm(r.T_tracker_robot, plain.T_tracker_robot), 0.01);
}

TEST(RobustRegistration, WorksWithoutTheRansacStartForFewOutliers) {
  const OutlierCell c = make_cell(12, 100, 0.05, 0.05);
  RobustRegistrationOptions o;
  o.ransac_start = false;
  o.loss = RobustLoss::kHuber;
  const RobustRegistrationResult r = register_points_robust(c.x, c.y, o);
  EXPECT_LT(corner_error_mm(r.T_tracker_robot, c.T), 0.1);
  EXPECT_EQ(r.ransac_median_mm, 0.0);
  for (std::size_t i : c.outliers) {
    EXPECT_TRUE(std::any_of(r.rejected.begin(), r.rejected.end(),
                            [i](const RejectedPair& p) { return p.index == i; }));
  }
}

TEST(RobustRegistration, SmallSetsKeepTheirInliers) {
  // The seed paper's Table 2 (5 pairs, ~4 um residuals, no outlier): nothing is rejected and the
  // result is the plain fit.
  Eigen::Matrix3Xd x(3, 5), y(3, 5);
  x << 728.47, 792.35, 1091.65, 1023.62, 841.23, 677.68, 695.69, 444.13, 216.96, -77.27, 1051.71,
      1114.41, 1079.60, 1345.48, 1055.14;
  y << -51.708, -114.406, -79.601, -345.479, -55.135, 1232.941, 1229.729, 896.118, 702.322, 481.266,
      -917.408, -851.120, -647.228, -783.898, -1050.294;
  const RobustRegistrationResult r = register_points_robust(x, y);
  EXPECT_TRUE(r.rejected.empty()) << r.rejected.front().reason;
  EXPECT_LT(corner_error_mm(r.T_tracker_robot, register_points(x, y).T_tracker_robot), 1e-9);

  // 8 pairs, one displaced by 10 mm: exactly that one is rejected.
  OutlierCell c = make_cell(31, 8, 0.05, 0.0);
  c.y(1, 5) += 10.0;
  const RobustRegistrationResult r8 = register_points_robust(c.x, c.y);
  ASSERT_EQ(r8.rejected.size(), 1U);
  EXPECT_EQ(r8.rejected[0].index, 5U);
  EXPECT_LT(corner_error_mm(r8.T_tracker_robot, c.T), 0.3);
}

TEST(RobustRegistration, DegenerateInputStillThrows) {
  Eigen::Matrix3Xd x(3, 4);
  x << 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_THROW((void)register_points_robust(x, x), CalibError);
}

}  // namespace
}  // namespace cellbench::calib
