#include "cellbench/calib/point_registration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

// The seed paper's Table 2: robot TCP0 (robot base) and tracker TCP0 (tracker frame), mm.
Eigen::Matrix3Xd table2_robot() {
  Eigen::Matrix3Xd p(3, 5);
  p << 728.47, 792.35, 1091.65, 1023.62, 841.23,  //
      677.68, 695.69, 444.13, 216.96, -77.27,     //
      1051.71, 1114.41, 1079.60, 1345.48, 1055.14;
  return p;
}

Eigen::Matrix3Xd table2_tracker() {
  Eigen::Matrix3Xd p(3, 5);
  p << -51.708, -114.406, -79.601, -345.479, -55.135,  //
      1232.941, 1229.729, 896.118, 702.322, 481.266,   //
      -917.408, -851.120, -647.228, -783.898, -1050.294;
  return p;
}

TEST(PointRegistration, ReproducesSeedPaperTable2) {
  const RegistrationResult res = register_points(table2_robot(), table2_tracker());
  Eigen::Matrix3d R_paper;
  R_paper << 0, 0, -1.0, -0.317, 0.948, 0, 0.948, 0.317, 0;
  const Eigen::Vector3d t_paper(1000.02, 821.749, -1823.392);
  const Eigen::Matrix3d R = res.T_tracker_robot.linear();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(R(r, c), R_paper(r, c), 1e-3) << r << "," << c;
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(res.T_tracker_robot.translation()(k), t_paper(k), 0.01);
  EXPECT_LT(res.rms_mm, 0.01);
  EXPECT_EQ(res.n, 5U);
  ASSERT_EQ(res.residuals_mm.size(), 5U);
  EXPECT_NEAR(res.scale_ratio, 1.0, 1e-4);
  // The quaternion is the rotation's, with w >= 0.
  EXPECT_GE(res.q_tracker_robot.w(), 0.0);
  EXPECT_LT((res.q_tracker_robot.toRotationMatrix() - R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(res.max_mm, *std::max_element(res.residuals_mm.begin(), res.residuals_mm.end()), 0);
}

struct Cell {
  Eigen::Isometry3d T_tracker_robot;
  Eigen::Matrix3Xd p_robot_mm;
  Eigen::Matrix3Xd p_tracker_mm;
};

// A seeded synthetic cell: random rotation and translation (metres away), robot points spread over
// a working volume, tracker points with isotropic Gaussian noise.
Cell make_cell(std::uint64_t seed, Eigen::Index n, double noise_mm,
               const Eigen::Vector3d& centre_mm = Eigen::Vector3d(1200, -300, 900),
               double half_side_mm = 400) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Cell cell;
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
  cell.T_tracker_robot = Eigen::Isometry3d::Identity();
  cell.T_tracker_robot.linear() = q.toRotationMatrix();
  cell.T_tracker_robot.translation() = Eigen::Vector3d(uni(rng), uni(rng), uni(rng)) * 3000.0;
  cell.p_robot_mm.resize(3, n);
  cell.p_tracker_mm.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p =
        centre_mm + half_side_mm * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    cell.p_robot_mm.col(i) = p;
    cell.p_tracker_mm.col(i) =
        cell.T_tracker_robot * p + noise_mm * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  }
  return cell;
}

double rotation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.linear() - b.linear()).cwiseAbs().maxCoeff();
}

double translation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).cwiseAbs().maxCoeff();
}

class SyntheticCells : public ::testing::TestWithParam<std::tuple<Eigen::Index, double>> {};

TEST_P(SyntheticCells, RecoversTransformAndAgreesWithUmeyama) {
  const auto [n, noise_mm] = GetParam();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Cell cell = make_cell(seed * 7919 + static_cast<std::uint64_t>(n), n, noise_mm);
    const RegistrationResult res = register_points(cell.p_robot_mm, cell.p_tracker_mm);
    const Eigen::Isometry3d T_umeyama(Eigen::umeyama(cell.p_robot_mm, cell.p_tracker_mm, false));
    EXPECT_LT(rotation_error(res.T_tracker_robot, T_umeyama), 1e-9) << "seed " << seed;
    EXPECT_LT(translation_error(res.T_tracker_robot, T_umeyama), 1e-9) << "seed " << seed;
    if (noise_mm == 0.0) {
      EXPECT_LT(rotation_error(res.T_tracker_robot, cell.T_tracker_robot), 1e-9);
      EXPECT_LT(translation_error(res.T_tracker_robot, cell.T_tracker_robot), 1e-9);
      EXPECT_LT(res.rms_mm, 1e-9);
    } else {
      // RMS residual of a 6-dof fit to isotropic noise: sqrt(3 (n-2)/n) sigma in expectation.
      const double expected =
          noise_mm * std::sqrt(3.0 * static_cast<double>(n - 2) / static_cast<double>(n));
      EXPECT_NEAR(res.rms_mm, expected, expected * (n >= 100 ? 0.2 : 0.9));
    }
    EXPECT_EQ(res.residuals_mm.size(), static_cast<std::size_t>(n));
  }
}

INSTANTIATE_TEST_SUITE_P(SizesAndNoise, SyntheticCells,
                         ::testing::Combine(::testing::Values<Eigen::Index>(5, 100, 10000, 100000),
                                            ::testing::Values(0.0, 0.001, 0.1)));

TEST(PointRegistration, MetresAwayWithMicrometreNoiseKeepsPrecision) {
  // Robot points 6 m from the origin, tracker 3 m away: the first-point reference shift keeps the
  // sums at the scale of the spread, so the fit stays exact to 1e-9 without noise.
  const Cell exact = make_cell(42, 2000, 0.0, Eigen::Vector3d(6000, -5500, 4000), 300);
  const RigidEstimate e = estimate_rigid_transform(exact.p_robot_mm, exact.p_tracker_mm);
  EXPECT_LT(rotation_error(e.T_tracker_robot, exact.T_tracker_robot), 1e-9);
  EXPECT_LT(translation_error(e.T_tracker_robot, exact.T_tracker_robot), 1e-9);

  const Cell noisy = make_cell(43, 2000, 0.001, Eigen::Vector3d(6000, -5500, 4000), 300);
  const RegistrationResult r = register_points(noisy.p_robot_mm, noisy.p_tracker_mm);
  const Eigen::Isometry3d T_umeyama(Eigen::umeyama(noisy.p_robot_mm, noisy.p_tracker_mm, false));
  EXPECT_LT(rotation_error(r.T_tracker_robot, T_umeyama), 1e-9);
  EXPECT_LT(translation_error(r.T_tracker_robot, T_umeyama), 1e-9);
  EXPECT_NEAR(r.rms_mm, 0.001 * std::sqrt(3.0), 0.0002);
}

TEST(PointRegistration, WeightsActLikeRepeatedPairs) {
  const Cell cell = make_cell(5, 20, 0.05);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(20);
  w(3) = 3.0;
  w(11) = 2.0;
  Eigen::Matrix3Xd xr(3, 23);
  Eigen::Matrix3Xd xt(3, 23);
  xr << cell.p_robot_mm, cell.p_robot_mm.col(3), cell.p_robot_mm.col(3), cell.p_robot_mm.col(11);
  xt << cell.p_tracker_mm, cell.p_tracker_mm.col(3), cell.p_tracker_mm.col(3),
      cell.p_tracker_mm.col(11);
  const RegistrationResult weighted = register_points(cell.p_robot_mm, cell.p_tracker_mm, w);
  const RegistrationResult repeated = register_points(xr, xt);
  EXPECT_LT(rotation_error(weighted.T_tracker_robot, repeated.T_tracker_robot), 1e-12);
  EXPECT_LT(translation_error(weighted.T_tracker_robot, repeated.T_tracker_robot), 1e-9);
  EXPECT_NEAR(weighted.rms_mm, repeated.rms_mm, 1e-12);
  // A weighted fit is not the unweighted one.
  const RegistrationResult plain = register_points(cell.p_robot_mm, cell.p_tracker_mm);
  EXPECT_GT(rotation_error(weighted.T_tracker_robot, plain.T_tracker_robot), 1e-9);
}

TEST(PointRegistration, EigenvalueSseMatchesExplicitResiduals) {
  const Cell cell = make_cell(9, 500, 0.02);
  const RigidEstimate e = estimate_rigid_transform(cell.p_robot_mm, cell.p_tracker_mm);
  const RegistrationResult r = register_points(cell.p_robot_mm, cell.p_tracker_mm);
  EXPECT_NEAR(e.sse_mm2, r.sse_mm2, 1e-6 * r.sse_mm2 + 1e-9);
}

TEST(PointRegistration, CoplanarPointsAreValid) {
  // All robot points on the plane z = 1000 (a typical single-height calibration pattern).
  Cell cell = make_cell(11, 30, 0.0);
  cell.p_robot_mm.row(2).setConstant(1000.0);
  for (Eigen::Index i = 0; i < cell.p_robot_mm.cols(); ++i) {
    cell.p_tracker_mm.col(i) = cell.T_tracker_robot * Eigen::Vector3d(cell.p_robot_mm.col(i));
  }
  const RegistrationResult res = register_points(cell.p_robot_mm, cell.p_tracker_mm);
  EXPECT_LT(rotation_error(res.T_tracker_robot, cell.T_tracker_robot), 1e-9);
  EXPECT_LT(translation_error(res.T_tracker_robot, cell.T_tracker_robot), 1e-9);
  EXPECT_NEAR(res.source_spread_mm2(2), 0.0, 1e-9);
}

TEST(PointRegistration, ThreeNonCollinearPointsSuffice) {
  const Cell cell = make_cell(12, 3, 0.0);
  const RegistrationResult res = register_points(cell.p_robot_mm, cell.p_tracker_mm);
  EXPECT_LT(rotation_error(res.T_tracker_robot, cell.T_tracker_robot), 1e-9);
}

void expect_error(CalibErrorKind kind, const std::string& needle, const auto& fn) {
  try {
    fn();
    ADD_FAILURE() << "expected a CalibError containing '" << needle << "'";
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(PointRegistrationErrors, FewerThanThreePairs) {
  const Cell cell = make_cell(1, 2, 0.0);
  expect_error(CalibErrorKind::kInvalidInput, "at least 3 point pairs",
               [&] { (void)register_points(cell.p_robot_mm, cell.p_tracker_mm); });
  const Eigen::Matrix3Xd none(3, 0);
  expect_error(CalibErrorKind::kInvalidInput, "got 0", [&] { (void)register_points(none, none); });
}

TEST(PointRegistrationErrors, MismatchedCounts) {
  const Cell a = make_cell(1, 6, 0.0);
  const Cell b = make_cell(1, 5, 0.0);
  expect_error(CalibErrorKind::kInvalidInput, "mismatched counts: 6 robot points but 5",
               [&] { (void)register_points(a.p_robot_mm, b.p_tracker_mm); });
  expect_error(CalibErrorKind::kInvalidInput, "6 point pairs but 4 weights", [&] {
    (void)register_points(a.p_robot_mm, a.p_tracker_mm, Eigen::VectorXd::Ones(4));
  });
}

TEST(PointRegistrationErrors, NanAndInfNameThePair) {
  Cell cell = make_cell(1, 8, 0.0);
  cell.p_robot_mm(1, 4) = std::numeric_limits<double>::quiet_NaN();
  expect_error(CalibErrorKind::kInvalidInput, "pair 4: robot point is not finite",
               [&] { (void)register_points(cell.p_robot_mm, cell.p_tracker_mm); });
  Cell cell2 = make_cell(1, 8, 0.0);
  cell2.p_tracker_mm(2, 6) = std::numeric_limits<double>::infinity();
  expect_error(CalibErrorKind::kInvalidInput, "pair 6: tracker point is not finite",
               [&] { (void)register_points(cell2.p_robot_mm, cell2.p_tracker_mm); });
  Cell cell3 = make_cell(1, 8, 0.0);
  cell3.p_robot_mm(0, 0) = -std::numeric_limits<double>::infinity();  // the reference pair
  expect_error(CalibErrorKind::kInvalidInput, "pair 0: robot point is not finite",
               [&] { (void)register_points(cell3.p_robot_mm, cell3.p_tracker_mm); });
}

TEST(PointRegistrationErrors, NonPositiveWeights) {
  const Cell cell = make_cell(1, 8, 0.0);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    Eigen::VectorXd w = Eigen::VectorXd::Ones(8);
    w(5) = bad;
    expect_error(CalibErrorKind::kInvalidInput, "pair 5: weight",
                 [&] { (void)register_points(cell.p_robot_mm, cell.p_tracker_mm, w); });
  }
}

TEST(PointRegistrationErrors, CollinearAndCoincidentPoints) {
  Cell cell = make_cell(1, 10, 0.0);
  for (Eigen::Index i = 0; i < 10; ++i) {
    cell.p_robot_mm.col(i) = Eigen::Vector3d(100, 200, 300) + i * Eigen::Vector3d(10, -5, 2.5);
    cell.p_tracker_mm.col(i) = cell.T_tracker_robot * Eigen::Vector3d(cell.p_robot_mm.col(i));
  }
  expect_error(CalibErrorKind::kDegenerate, "collinear",
               [&] { (void)register_points(cell.p_robot_mm, cell.p_tracker_mm); });
  cell.p_robot_mm.colwise() = Eigen::Vector3d(1, 2, 3);
  expect_error(CalibErrorKind::kDegenerate, "coincide",
               [&] { (void)register_points(cell.p_robot_mm, cell.p_tracker_mm); });
}

TEST(PointRegistration, AcceptsStridedInput) {
  // A block of every other column of a wider matrix (outer stride 6) is copied, then solved.
  const Cell cell = make_cell(3, 40, 0.0);
  Eigen::Matrix<double, 6, Eigen::Dynamic> stacked(6, 40);
  stacked << cell.p_robot_mm, cell.p_tracker_mm;
  const RegistrationResult res = register_points(stacked.topRows<3>(), stacked.bottomRows<3>());
  EXPECT_LT(rotation_error(res.T_tracker_robot, cell.T_tracker_robot), 1e-9);
}

}  // namespace
}  // namespace cellbench::calib
