#include "horn_eigen.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

namespace cellbench::calib::detail {
namespace {

// Relative gap below which the closed-form eigenvector is not trusted.
constexpr double kMinRelativeGap = 1e-4;
constexpr int kMaxNewton = 60;

// 3x3 determinant of rows r0, r1, r2 and columns c0, c1, c2 of A.
double minor3(const Eigen::Matrix4d& A, int r0, int r1, int r2, int c0, int c1, int c2) {
  return A(r0, c0) * (A(r1, c1) * A(r2, c2) - A(r1, c2) * A(r2, c1)) -
         A(r0, c1) * (A(r1, c0) * A(r2, c2) - A(r1, c2) * A(r2, c0)) +
         A(r0, c2) * (A(r1, c0) * A(r2, c1) - A(r1, c1) * A(r2, c0));
}

}  // namespace

LargestEigenpair largest_eigenpair_reference(const Eigen::Matrix4d& N) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(N);
  LargestEigenpair out;
  out.vector = eig.eigenvectors().col(3);
  out.lambda1 = eig.eigenvalues()(3);
  out.lambda2 = eig.eigenvalues()(2);
  out.used_fallback = true;
  return out;
}

LargestEigenpair largest_eigenpair(const Eigen::Matrix4d& N) {
  // Characteristic polynomial of a traceless symmetric matrix: l^4 + c2 l^2 + c1 l + c0 with
  // c2 = -tr(N^2)/2, c1 = -tr(N^3)/3, c0 = det(N) (Newton's identities).
  const Eigen::Matrix4d N2 = N * N;
  const double p2 = N2.trace();
  if (!(p2 > 0.0) || !std::isfinite(p2)) return largest_eigenpair_reference(N);
  const double c2 = -0.5 * p2;
  const double c1 = -(N2.cwiseProduct(N.transpose())).sum() / 3.0;
  const double c0 = N.determinant();
  const auto quartic = [&](double l) { return ((l * l + c2) * l + c1) * l + c0; };
  const auto dquartic = [&](double l) { return (4.0 * l * l + 2.0 * c2) * l + c1; };

  // Every |eigenvalue| <= sqrt(sum of squares) = sqrt(tr N^2): start above the largest root.
  double l1 = std::sqrt(p2);
  bool converged = false;
  for (int it = 0; it < kMaxNewton; ++it) {
    const double d = dquartic(l1);
    if (!(d > 0.0)) break;
    const double step = quartic(l1) / d;
    l1 -= step;
    if (std::abs(step) <= 1e-15 * std::sqrt(p2)) {
      converged = true;
      break;
    }
  }
  if (!converged) return largest_eigenpair_reference(N);

  // Deflate: quartic = (l - l1)(l^3 + l1 l^2 + (c2 + l1^2) l + (c1 + l1 c2 + l1^3)).
  const double b2 = l1;
  const double b1 = c2 + l1 * l1;
  const double b0 = c1 + l1 * c2 + l1 * l1 * l1;
  double l2 = l1;
  for (int it = 0; it < kMaxNewton; ++it) {
    const double f = ((l2 + b2) * l2 + b1) * l2 + b0;
    const double d = (3.0 * l2 + 2.0 * b2) * l2 + b1;
    if (!(d > 0.0)) break;
    const double step = f / d;
    l2 -= step;
    if (std::abs(step) <= 1e-15 * std::sqrt(p2)) break;
  }
  if (!(l1 - l2 > kMinRelativeGap * std::abs(l1))) return largest_eigenpair_reference(N);

  // Eigenvector: the largest column of the adjugate of A = N - l1 I (rank 3 for a simple root).
  const Eigen::Matrix4d A = N - l1 * Eigen::Matrix4d::Identity();
  Eigen::Vector4d best = Eigen::Vector4d::Zero();
  double best_norm = 0.0;
  static constexpr int kOthers[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (int j = 0; j < 4; ++j) {  // column j of adj(A): cofactors of row j
    const int* r = kOthers[j];
    Eigen::Vector4d v;
    for (int i = 0; i < 4; ++i) {
      const int* c = kOthers[i];
      const double sign = ((i + j) % 2 == 0) ? 1.0 : -1.0;
      v(i) = sign * minor3(A, r[0], r[1], r[2], c[0], c[1], c[2]);
    }
    const double nv = v.squaredNorm();
    if (nv > best_norm) {
      best_norm = nv;
      best = v;
    }
  }
  if (!(best_norm > 0.0)) return largest_eigenpair_reference(N);
  best /= std::sqrt(best_norm);
  if (!((A * best).norm() <= 1e-9 * std::sqrt(p2))) return largest_eigenpair_reference(N);

  LargestEigenpair out;
  out.vector = best;
  out.lambda1 = l1;
  out.lambda2 = l2;
  return out;
}

}  // namespace cellbench::calib::detail
