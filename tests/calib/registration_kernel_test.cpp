// The private kernels behind point_registration: the AVX2 accumulation against the scalar one, and
// the closed-form largest eigenpair against Eigen's iterative solver.
#include "registration_kernel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "horn_eigen.hpp"

namespace cellbench::calib::detail {
namespace {

void expect_sums_near(const RawSums& a, const RawSums& b, double tol) {
  const auto near = [tol](double u, double v) {
    return std::abs(u - v) <= tol * (1 + std::abs(v));
  };
  EXPECT_TRUE(near(a.w, b.w));
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_TRUE(near(a.sx[k], b.sx[k])) << k;
    EXPECT_TRUE(near(a.sy[k], b.sy[k])) << k;
  }
  for (std::size_t k = 0; k < 9; ++k) EXPECT_TRUE(near(a.pxy[k], b.pxy[k])) << k;
  for (std::size_t k = 0; k < 6; ++k) EXPECT_TRUE(near(a.pxx[k], b.pxx[k])) << k;
  EXPECT_TRUE(near(a.qy, b.qy));
  EXPECT_EQ(a.min_w, b.min_w);
}

TEST(RegistrationKernel, Avx2MatchesScalarForEverySizeAndRemainder) {
  if (!avx2_available()) GTEST_SKIP() << "CPU has no AVX2+FMA";
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> uni(-1000.0, 1000.0);
  std::uniform_real_distribution<double> wdist(0.1, 3.0);
  for (std::ptrdiff_t n : {1, 3, 4, 5, 7, 255, 256, 257, 1023, 5000}) {
    Eigen::Matrix3Xd x(3, n);
    Eigen::Matrix3Xd y(3, n);
    Eigen::VectorXd w(n);
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      x.col(i) = Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
      y.col(i) = Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
      w(i) = wdist(rng);
    }
    const std::array<double, 3> x0{x(0, 0), x(1, 0), x(2, 0)};
    const std::array<double, 3> y0{y(0, 0), y(1, 0), y(2, 0)};
    for (const double* wp : std::array<const double*, 2>{nullptr, w.data()}) {
      const RawSums s = accumulate_with(Kernel::kScalar, x.data(), y.data(), wp, n, x0, y0);
      const RawSums v = accumulate_with(Kernel::kAvx2, x.data(), y.data(), wp, n, x0, y0);
      SCOPED_TRACE(::testing::Message() << "n=" << n << (wp ? " weighted" : ""));
      expect_sums_near(v, s, 1e-12);
      if (wp != nullptr) {
        EXPECT_EQ(s.min_w, w.minCoeff());
      }
    }
  }
}

Eigen::Matrix4d horn_matrix(const Eigen::Matrix3d& S) {
  Eigen::Matrix4d N;
  // clang-format off
    N << S(0,0)+S(1,1)+S(2,2), S(1,2)-S(2,1), S(2,0)-S(0,2), S(0,1)-S(1,0),
         S(1,2)-S(2,1), S(0,0)-S(1,1)-S(2,2), S(0,1)+S(1,0), S(2,0)+S(0,2),
         S(2,0)-S(0,2), S(0,1)+S(1,0), -S(0,0)+S(1,1)-S(2,2), S(1,2)+S(2,1),
         S(0,1)-S(1,0), S(2,0)+S(0,2), S(1,2)+S(2,1), -S(0,0)-S(1,1)+S(2,2);
  // clang-format on
  return N;
}

// Random correlation matrices of every scale and shape (many near-degenerate): closed form or
// fallback, the answer must be the iterative solver's.
TEST(HornEigen, AgreesWithIterativeSolverOnArbitraryMatrices) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d S;
    for (int k = 0; k < 9; ++k) S(k / 3, k % 3) = g(rng) * std::pow(10.0, 6 * (g(rng) > 0));
    const Eigen::Matrix4d N = horn_matrix(S);
    const LargestEigenpair fast = largest_eigenpair(N);
    const LargestEigenpair ref = largest_eigenpair_reference(N);
    const double scale = N.norm();
    EXPECT_NEAR(fast.lambda1, ref.lambda1, 1e-10 * scale);
    EXPECT_NEAR(fast.lambda2, ref.lambda2, 1e-8 * scale);
    // Same vector up to sign.
    EXPECT_NEAR(std::abs(fast.vector.dot(ref.vector)), 1.0, 1e-9) << trial;
  }
}

// Matrices of real registrations (rotation times a spread-out scatter plus noise) take the closed
// form; the fallback is for near-degenerate geometry only.
TEST(HornEigen, RegistrationMatricesUseTheClosedForm) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> g(0.0, 1.0);
  int closed_form = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    Eigen::Matrix3d A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = 300.0 * g(rng);
    const Eigen::Matrix3d C = A * A.transpose();  // source scatter, mm^2
    Eigen::Matrix3d noise;
    for (int k = 0; k < 9; ++k) noise(k / 3, k % 3) = g(rng);
    const Eigen::Matrix4d N = horn_matrix(C * R.transpose() + noise);
    const LargestEigenpair fast = largest_eigenpair(N);
    const LargestEigenpair ref = largest_eigenpair_reference(N);
    EXPECT_NEAR(std::abs(fast.vector.dot(ref.vector)), 1.0, 1e-12);
    if (!fast.used_fallback) ++closed_form;
  }
  EXPECT_GE(closed_form, 995);
}

TEST(HornEigen, RepeatedLargestEigenvalueFallsBack) {
  // N of the identity correlation: eigenvalues 3, -1, -1, -1 (simple) vs a rank-1 S (collinear
  // points): eigenvalues s, s, -s, -s, a double largest root.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  S(0, 0) = 5.0;
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  N.diagonal() << 5.0, 5.0, -5.0, -5.0;
  const LargestEigenpair e = largest_eigenpair(N);
  EXPECT_TRUE(e.used_fallback);
  EXPECT_NEAR(e.lambda1, 5.0, 1e-12);
}

}  // namespace
}  // namespace cellbench::calib::detail
