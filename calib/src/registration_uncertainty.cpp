#include "cellbench/calib/registration_uncertainty.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

RegistrationCovariance registration_covariance(const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
                                               const Eigen::Isometry3d& T_tracker_robot,
                                               double sigma_mm,
                                               const Eigen::Ref<const Eigen::VectorXd>& weights) {
  const Eigen::Index n = p_robot_mm.cols();
  if (n < 3) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "at least 3 point pairs are needed, got " + std::to_string(n));
  }
  if (weights.size() != 0 && weights.size() != n) {
    throw CalibError(CalibErrorKind::kInvalidInput, "mismatched counts: points and weights");
  }
  // Normal matrix of r_i = y_i - (R x_i + t): d(R x_i + t)/dd = -[R x_i]x, d/dt = I. Built about
  // the mapped centroid (where the blocks decouple) and shifted back, for conditioning.
  const Eigen::Matrix3d R = T_tracker_robot.linear();
  double W = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double wi = weights.size() ? weights(i) : 1.0;
    W += wi;
    c += wi * p_robot_mm.col(i);
  }
  c /= W;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();  // centred scatter, tracker orientation
  for (Eigen::Index i = 0; i < n; ++i) {
    const double wi = weights.size() ? weights(i) : 1.0;
    const Eigen::Vector3d d = R * (Eigen::Vector3d(p_robot_mm.col(i)) - c);
    C += wi * d * d.transpose();
  }
  const Eigen::Matrix3d inertia = C.trace() * Eigen::Matrix3d::Identity() - C;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(inertia);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * inertia.trace())) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "robot points are collinear: the rotation covariance is unbounded");
  }
  RegistrationCovariance out;
  out.sigma_mm = sigma_mm;
  const double s2 = sigma_mm * sigma_mm;
  out.rotation_rad2 = s2 * ldlt.solve(Eigen::Matrix3d::Identity());
  out.centroid_mm2 = s2 / W * Eigen::Matrix3d::Identity();
  // t = y_c - R c with y_c the mapped centroid: dt = dy_c + [R c]x dd.
  const Eigen::Matrix3d L = skew(R * c);
  out.translation_mm2 = out.centroid_mm2 + L * out.rotation_rad2 * L.transpose();
  out.covariance.block<3, 3>(0, 0) = out.rotation_rad2;
  out.covariance.block<3, 3>(3, 3) = out.translation_mm2;
  out.covariance.block<3, 3>(3, 0) = L * out.rotation_rad2;
  out.covariance.block<3, 3>(0, 3) = out.covariance.block<3, 3>(3, 0).transpose();
  return out;
}

double sigma_from_residuals_mm(double sse_mm2, std::size_t n) {
  const double dof = 3.0 * static_cast<double>(n) - 6.0;
  return dof > 0.0 ? std::sqrt(std::max(0.0, sse_mm2) / dof) : 0.0;
}

Eigen::Matrix3d mapped_point_covariance(const RegistrationCovariance& cov,
                                        const Eigen::Isometry3d& T_tracker_robot,
                                        const Eigen::Vector3d& p_robot_mm) {
  // y = R x + t, dy = -[R x]x dd + dt.
  Eigen::Matrix<double, 3, 6> J;
  J.block<3, 3>(0, 0) = -skew(T_tracker_robot.linear() * p_robot_mm);
  J.block<3, 3>(0, 3).setIdentity();
  return J * cov.covariance * J.transpose();
}

std::vector<double> predicted_tre_mm(const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
                                     double fle_rms_mm,
                                     const Eigen::Ref<const Eigen::Matrix3Xd>& targets_robot_mm) {
  const Eigen::Index n = p_robot_mm.cols();
  if (n < 3) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "at least 3 fiducials are needed, got " + std::to_string(n));
  }
  const Eigen::Vector3d c = p_robot_mm.rowwise().mean();
  const Eigen::Matrix3Xd d = p_robot_mm.colwise() - c;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d * d.transpose() /
                                                           static_cast<double>(n));
  const Eigen::Vector3d lambda = eig.eigenvalues();  // variance along each principal axis
  const Eigen::Matrix3d axes = eig.eigenvectors();
  // f_k^2: mean squared distance of the fiducials from axis k = sum of the other two variances.
  Eigen::Vector3d f2;
  for (int k = 0; k < 3; ++k) f2(k) = lambda.sum() - lambda(k);
  if (!(f2.minCoeff() > 1e-12 * lambda.sum())) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "fiducials are collinear: the target registration error is unbounded");
  }
  std::vector<double> out;
  for (Eigen::Index j = 0; j < targets_robot_mm.cols(); ++j) {
    const Eigen::Vector3d r = axes.transpose() * (Eigen::Vector3d(targets_robot_mm.col(j)) - c);
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double dk2 = r.squaredNorm() - r(k) * r(k);  // squared distance from axis k
      sum += dk2 / f2(k);
    }
    out.push_back(std::sqrt(fle_rms_mm * fle_rms_mm / static_cast<double>(n) * (1.0 + sum / 3.0)));
  }
  return out;
}

HoldOutValidation validate_held_out(const Eigen::Isometry3d& T_tracker_robot,
                                    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
                                    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm) {
  if (p_robot_mm.cols() != p_tracker_mm.cols() || p_robot_mm.cols() == 0) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "held-out sets must be non-empty and of equal size (" +
                         std::to_string(p_robot_mm.cols()) + " vs " +
                         std::to_string(p_tracker_mm.cols()) + ")");
  }
  HoldOutValidation out;
  double sse = 0.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < p_robot_mm.cols(); ++i) {
    const double e = (Eigen::Vector3d(p_tracker_mm.col(i)) -
                      T_tracker_robot * Eigen::Vector3d(p_robot_mm.col(i)))
                         .norm();
    out.errors_mm.push_back(e);
    out.max_mm = std::max(out.max_mm, e);
    sse += e * e;
    sum += e;
  }
  const auto m = static_cast<double>(p_robot_mm.cols());
  out.rms_mm = std::sqrt(sse / m);
  out.mean_mm = sum / m;
  return out;
}

}  // namespace cellbench::calib
