#include "cellbench/calib/point_registration.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/horn_solver.hpp"
#include "horn_eigen.hpp"
#include "registration_kernel.hpp"

namespace cellbench::calib {
namespace {

[[noreturn]] void throw_invalid(const std::string& what) {
  throw CalibError(CalibErrorKind::kInvalidInput, what);
}

// Called only when the sums came out non-finite or a weight was not positive: finds the first
// offending pair so the message can name it (the fast path never pays for this scan).
[[noreturn]] void report_bad_input(const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                   const Eigen::Ref<const Eigen::Matrix3Xd>& y,
                                   const Eigen::Ref<const Eigen::VectorXd>& w) {
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    if (!x.col(i).allFinite()) {
      throw_invalid("pair " + std::to_string(i) + ": robot point is not finite (NaN or Inf)");
    }
    if (!y.col(i).allFinite()) {
      throw_invalid("pair " + std::to_string(i) + ": tracker point is not finite (NaN or Inf)");
    }
    if (w.size() > 0 && !(w(i) > 0.0 && std::isfinite(w(i)))) {
      throw_invalid("pair " + std::to_string(i) + ": weight " + std::to_string(w(i)) +
                    " is not a positive finite number");
    }
  }
  throw_invalid("weighted sums overflowed (coordinates or weights too large)");
}

}  // namespace

RigidEstimate solve_horn(const CentredMoments& m, const RegistrationOptions& options) {
  // Source spread: eigenvalues of the centred scatter per unit weight, descending.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread;
  spread.computeDirect(m.source_scatter / m.weight_sum, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev_src = spread.eigenvalues().reverse().cwiseMax(0.0);
  const double scale2 = std::max(1.0, m.mean_source.squaredNorm());
  if (ev_src(0) <= 1e-20 * scale2) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "all robot points coincide: the rotation is undetermined");
  }
  if (ev_src(1) <= options.collinear_tolerance * ev_src(0)) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "robot points are collinear: the rotation about their common line is "
                     "undetermined (use at least 3 points that span a plane)");
  }

  const Eigen::Matrix3d& S = m.cross;
  Eigen::Matrix4d N;
  // clang-format off
  N << S(0,0) + S(1,1) + S(2,2), S(1,2) - S(2,1),           S(2,0) - S(0,2),           S(0,1) - S(1,0),
       S(1,2) - S(2,1),           S(0,0) - S(1,1) - S(2,2), S(0,1) + S(1,0),           S(2,0) + S(0,2),
       S(2,0) - S(0,2),           S(0,1) + S(1,0),          -S(0,0) + S(1,1) - S(2,2), S(1,2) + S(2,1),
       S(0,1) - S(1,0),           S(2,0) + S(0,2),           S(1,2) + S(2,1),          -S(0,0) - S(1,1) + S(2,2);
  // clang-format on
  const detail::LargestEigenpair eig = detail::largest_eigenpair(N);
  Eigen::Vector4d v = eig.vector;
  if (v(0) < 0.0) v = -v;
  const Eigen::Quaterniond q = Eigen::Quaterniond(v(0), v(1), v(2), v(3)).normalized();
  const Eigen::Matrix3d R = q.toRotationMatrix();

  RigidEstimate out;
  out.n = m.n;
  out.weight_sum = m.weight_sum;
  out.q_tracker_robot = q;
  out.T_tracker_robot.linear() = R;
  out.T_tracker_robot.translation() = m.mean_target - R * m.mean_source;
  const double source_sq = m.source_scatter.trace();
  out.sse_mm2 = std::max(0.0, source_sq + m.target_sq - 2.0 * eig.lambda1);
  out.rms_mm = std::sqrt(out.sse_mm2 / m.weight_sum);
  out.eigen_gap =
      std::abs(eig.lambda1) > 0.0 ? (eig.lambda1 - eig.lambda2) / std::abs(eig.lambda1) : 0.0;
  out.scale_ratio = std::sqrt(m.target_sq / source_sq);
  out.source_spread_mm2 = ev_src;
  out.centroid_robot_mm = m.mean_source;
  out.centroid_tracker_mm = m.mean_target;
  return out;
}

RigidEstimate estimate_rigid_transform(const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
                                       const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
                                       const Eigen::Ref<const Eigen::VectorXd>& weights,
                                       const RegistrationOptions& options) {
  const Eigen::Index n = p_robot_mm.cols();
  if (p_tracker_mm.cols() != n) {
    throw_invalid("mismatched counts: " + std::to_string(n) + " robot points but " +
                  std::to_string(p_tracker_mm.cols()) + " tracker points");
  }
  if (weights.size() != 0 && weights.size() != n) {
    throw_invalid("mismatched counts: " + std::to_string(n) + " point pairs but " +
                  std::to_string(weights.size()) + " weights");
  }
  if (n < 3) {
    throw_invalid("at least 3 point pairs are needed, got " + std::to_string(n));
  }
  // Ref<const Matrix3Xd> has an inner stride of 1 and an outer stride of 3 (one column = 3
  // doubles).
  if (p_robot_mm.outerStride() != 3 || p_tracker_mm.outerStride() != 3) {
    const Eigen::Matrix3Xd x = p_robot_mm;
    const Eigen::Matrix3Xd y = p_tracker_mm;
    return estimate_rigid_transform(x, y, weights, options);
  }

  const std::array<double, 3> x0{p_robot_mm(0, 0), p_robot_mm(1, 0), p_robot_mm(2, 0)};
  const std::array<double, 3> y0{p_tracker_mm(0, 0), p_tracker_mm(1, 0), p_tracker_mm(2, 0)};
  const detail::RawSums s =
      detail::accumulate(p_robot_mm.data(), p_tracker_mm.data(),
                         weights.size() == 0 ? nullptr : weights.data(), n, x0, y0);
  if (!s.finite() || !(s.min_w > 0.0) ||
      !std::isfinite(x0[0] + x0[1] + x0[2] + y0[0] + y0[1] + y0[2])) {
    report_bad_input(p_robot_mm, p_tracker_mm, weights);
  }

  CentredMoments m;
  m.n = static_cast<std::size_t>(n);
  m.weight_sum = s.w;
  const Eigen::Vector3d xbar(s.sx[0] / s.w, s.sx[1] / s.w, s.sx[2] / s.w);
  const Eigen::Vector3d ybar(s.sy[0] / s.w, s.sy[1] / s.w, s.sy[2] / s.w);
  Eigen::Matrix3d pxy;
  pxy << s.pxy[0], s.pxy[1], s.pxy[2], s.pxy[3], s.pxy[4], s.pxy[5], s.pxy[6], s.pxy[7], s.pxy[8];
  Eigen::Matrix3d pxx;
  pxx << s.pxx[0], s.pxx[1], s.pxx[2], s.pxx[1], s.pxx[3], s.pxx[4], s.pxx[2], s.pxx[4], s.pxx[5];
  m.cross = pxy - s.w * xbar * ybar.transpose();
  m.source_scatter = pxx - s.w * xbar * xbar.transpose();
  m.target_sq = std::max(0.0, s.qy - s.w * ybar.squaredNorm());
  m.mean_source = Eigen::Vector3d(x0[0], x0[1], x0[2]) + xbar;
  m.mean_target = Eigen::Vector3d(y0[0], y0[1], y0[2]) + ybar;
  return solve_horn(m, options);
}

std::vector<double> residuals_mm(const Eigen::Isometry3d& T_tracker_robot,
                                 const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
                                 const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm) {
  std::vector<double> r(static_cast<std::size_t>(p_robot_mm.cols()));
  for (Eigen::Index i = 0; i < p_robot_mm.cols(); ++i) {
    r[static_cast<std::size_t>(i)] =
        (p_tracker_mm.col(i) - T_tracker_robot * Eigen::Vector3d(p_robot_mm.col(i))).norm();
  }
  return r;
}

RegistrationResult register_points(const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
                                   const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
                                   const Eigen::Ref<const Eigen::VectorXd>& weights,
                                   const RegistrationOptions& options) {
  RegistrationResult out;
  static_cast<RigidEstimate&>(out) =
      estimate_rigid_transform(p_robot_mm, p_tracker_mm, weights, options);
  out.residuals_mm = residuals_mm(out.T_tracker_robot, p_robot_mm, p_tracker_mm);
  // The explicit residuals are more precise than the eigenvalue form; report RMS from them.
  double sse = 0.0;
  for (std::size_t i = 0; i < out.residuals_mm.size(); ++i) {
    const double wi = weights.size() == 0 ? 1.0 : weights(static_cast<Eigen::Index>(i));
    sse += wi * out.residuals_mm[i] * out.residuals_mm[i];
    out.max_mm = std::max(out.max_mm, out.residuals_mm[i]);
  }
  out.sse_mm2 = sse;
  out.rms_mm = std::sqrt(sse / out.weight_sum);
  return out;
}

}  // namespace cellbench::calib
