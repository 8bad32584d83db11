#include "cellbench/calib/joint_calibration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/point_registration.hpp"
#include "cellbench/calib/pose_checks.hpp"

namespace cellbench::calib {
namespace {

using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec9 = Eigen::Matrix<double, 9, 1>;

struct State {
  Eigen::Matrix3d R_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

class Problem {
 public:
  Problem(std::span<const Eigen::Isometry3d> poses, const Eigen::Ref<const Eigen::Matrix3Xd>& y,
          const Eigen::Ref<const Eigen::VectorXd>& w)
      : poses_(poses), y_(y), w_(w) {}

  [[nodiscard]] std::size_t size() const { return poses_.size(); }
  [[nodiscard]] double weight(std::size_t i) const {
    return w_.size() == 0 ? 1.0 : w_(static_cast<Eigen::Index>(i));
  }
  [[nodiscard]] Eigen::Vector3d residual(const State& s, std::size_t i) const {
    const Eigen::Isometry3d& F = poses_[i];
    return s.R_b * (F.linear() * s.t + F.translation()) + s.t_b -
           Eigen::Vector3d(y_.col(static_cast<Eigen::Index>(i)));
  }
  [[nodiscard]] double cost(const State& s) const {
    double c = 0.0;
    for (std::size_t i = 0; i < size(); ++i) c += weight(i) * residual(s, i).squaredNorm();
    return c;
  }
  // Normal equations J^T W J and J^T W r at s: r_i = R_b q_i + t_b - y_i with
  // dr/d(theta) = -[R_b q_i]x, dr/dt_b = I, dr/dt = R_b R_i.
  void normal_equations(const State& s, Mat9& H, Vec9& g) const {
    H.setZero();
    g.setZero();
    Eigen::Matrix<double, 3, 9> J;
    for (std::size_t i = 0; i < size(); ++i) {
      const Eigen::Isometry3d& F = poses_[i];
      const Eigen::Vector3d Rq = s.R_b * (F.linear() * s.t + F.translation());
      J.block<3, 3>(0, 0) = -skew(Rq);
      J.block<3, 3>(0, 3).setIdentity();
      J.block<3, 3>(0, 6) = s.R_b * F.linear();
      const double wi = weight(i);
      H.noalias() += wi * J.transpose() * J;
      g.noalias() +=
          wi * J.transpose() * (Rq + s.t_b - Eigen::Vector3d(y_.col(static_cast<Eigen::Index>(i))));
    }
  }
  [[nodiscard]] Eigen::Matrix3Xd tool_points(const Eigen::Vector3d& t) const {
    Eigen::Matrix3Xd q(3, static_cast<Eigen::Index>(size()));
    for (std::size_t i = 0; i < size(); ++i) {
      q.col(static_cast<Eigen::Index>(i)) = poses_[i] * t;
    }
    return q;
  }
  // Weighted closed-form tool offset for a fixed base.
  [[nodiscard]] Eigen::Vector3d best_tool(const Eigen::Matrix3d& R_b,
                                          const Eigen::Vector3d& t_b) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double wsum = 0.0;
    for (std::size_t i = 0; i < size(); ++i) {
      const Eigen::Isometry3d& F = poses_[i];
      const double wi = weight(i);
      sum += wi * F.linear().transpose() *
             (R_b.transpose() * (Eigen::Vector3d(y_.col(static_cast<Eigen::Index>(i))) - t_b) -
              F.translation());
      wsum += wi;
    }
    return sum / wsum;
  }
  [[nodiscard]] const Eigen::Ref<const Eigen::Matrix3Xd>& tracker() const { return y_; }
  [[nodiscard]] const Eigen::Ref<const Eigen::VectorXd>& weights() const { return w_; }
  [[nodiscard]] std::span<const Eigen::Isometry3d> poses() const { return poses_; }

 private:
  std::span<const Eigen::Isometry3d> poses_;
  const Eigen::Ref<const Eigen::Matrix3Xd>& y_;
  const Eigen::Ref<const Eigen::VectorXd>& w_;
};

std::string vec_text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// Throws kUnidentifiable when the column-scaled normal matrix has (near) null directions, and
// names them. Returns sigma_min / sigma_max.
double check_identifiable(const Mat9& H, double length_mm, std::span<const Eigen::Isometry3d> poses,
                          double min_rel) {
  Vec9 d = Vec9::Ones();
  d.head<3>().setConstant(1.0 / length_mm);  // theta = (L theta) / L: scaled columns in mm
  const Mat9 Hs = d.asDiagonal() * H * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat9> eig(Hs);
  const Vec9 ev = eig.eigenvalues().cwiseMax(0.0);  // ascending
  const double rel = ev(8) > 0.0 ? std::sqrt(ev(0) / ev(8)) : 0.0;
  if (rel >= min_rel) return rel;

  int nullity = 0;
  while (nullity < 9 && std::sqrt(ev(nullity) / ev(8)) < min_rel) ++nullity;
  std::ostringstream msg;
  msg.precision(3);
  msg << "pose set is unidentifiable (" << nullity << " undetermined direction"
      << (nullity > 1 ? "s" : "") << ", sigma_min/sigma_max = " << std::scientific << rel << "): ";
  if (max_relative_rotation_rad(poses) < 1e-6) {
    msg << "all flange orientations are equal (pure translations), so the tool offset "
           "p_flange_tool cannot be told apart from the base translation; add wrist rotations "
           "about "
           "at least two non-parallel axes";
    throw CalibError(CalibErrorKind::kUnidentifiable, msg.str());
  }
  if (nullity == 1) {
    const Vec9 v = eig.eigenvectors().col(0);
    const Eigen::Vector3d tool = v.tail<3>();
    if (tool.norm() > 0.5) {
      msg << "the tool offset component along flange axis " << vec_text(tool.normalized())
          << " is undetermined because the flange rotates about that one axis only; add rotations "
             "about a second, non-parallel axis";
      throw CalibError(CalibErrorKind::kUnidentifiable, msg.str());
    }
  }
  // General case: say which parameter groups the null directions involve.
  double rot = 0.0;
  double trans = 0.0;
  double tool = 0.0;
  for (int k = 0; k < nullity; ++k) {
    const Vec9 v = eig.eigenvectors().col(k);
    rot += v.head<3>().squaredNorm();
    trans += v.segment<3>(3).squaredNorm();
    tool += v.tail<3>().squaredNorm();
  }
  msg << "undetermined:";
  if (rot > 0.1) msg << " base rotation";
  if (trans > 0.1) msg << " base translation";
  if (tool > 0.1) msg << " tool offset";
  msg << "; spread the poses over the volume and rotate the wrist about at least two axes";
  throw CalibError(CalibErrorKind::kUnidentifiable, msg.str());
}

}  // namespace

JointCalibrationResult calibrate_joint(std::span<const Eigen::Isometry3d> T_robot_flange,
                                       const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
                                       const Eigen::Ref<const Eigen::VectorXd>& weights,
                                       const JointCalibrationOptions& options) {
  check_pose_set(T_robot_flange, p_tracker_mm, 4);
  const std::size_t n = T_robot_flange.size();
  if (weights.size() != 0) {
    if (static_cast<std::size_t>(weights.size()) != n) {
      throw CalibError(CalibErrorKind::kInvalidInput,
                       "mismatched counts: " + std::to_string(n) + " poses but " +
                           std::to_string(weights.size()) + " weights");
    }
    for (Eigen::Index i = 0; i < weights.size(); ++i) {
      if (!(weights(i) > 0.0) || !std::isfinite(weights(i))) {
        throw CalibError(CalibErrorKind::kInvalidInput,
                         "pose " + std::to_string(i) + ": weight is not a positive finite number");
      }
    }
  }
  const Problem problem(T_robot_flange, p_tracker_mm, weights);

  // Start: t = 0, then alternate the two exact half-steps (cost never increases).
  State s;
  for (int k = 0; k < std::max(1, options.alternation_iterations); ++k) {
    const RigidEstimate base =
        estimate_rigid_transform(problem.tool_points(s.t), p_tracker_mm, weights);
    s.R_b = base.T_tracker_robot.linear();
    s.t_b = base.T_tracker_robot.translation();
    s.t = problem.best_tool(s.R_b, s.t_b);
  }

  // Characteristic length: RMS distance of the tool points from their centroid.
  const Eigen::Matrix3Xd q = problem.tool_points(s.t);
  const double length_mm = std::max(
      1e-9, std::sqrt((q.colwise() - q.rowwise().mean()).squaredNorm() / static_cast<double>(n)));

  Mat9 H;
  Vec9 g;
  problem.normal_equations(s, H, g);
  JointCalibrationResult out;
  out.relative_singular_value =
      check_identifiable(H, length_mm, T_robot_flange, options.min_relative_singular_value);

  // Levenberg-Marquardt with a diagonal (Marquardt) damping.
  double cost = problem.cost(s);
  double mu = 1e-6;
  bool converged = false;
  int it = 0;
  for (; it < options.max_iterations && !converged; ++it) {
    problem.normal_equations(s, H, g);
    for (int attempt = 0; attempt < 30; ++attempt) {
      Mat9 A = H;
      A.diagonal() += mu * H.diagonal();
      const Vec9 delta = -A.ldlt().solve(g);
      State trial = s;
      trial.R_b = Eigen::AngleAxisd(delta.head<3>().norm(),
                                    delta.head<3>().norm() > 0.0
                                        ? Eigen::Vector3d(delta.head<3>().normalized())
                                        : Eigen::Vector3d::UnitX())
                      .toRotationMatrix() *
                  s.R_b;
      trial.t_b += delta.segment<3>(3);
      trial.t += delta.tail<3>();
      const double step_mm =
          delta.head<3>().norm() * length_mm + delta.segment<3>(3).norm() + delta.tail<3>().norm();
      const double trial_cost = problem.cost(trial);
      if (trial_cost <= cost) {
        s = trial;
        cost = trial_cost;
        mu = std::max(1e-12, mu / 3.0);
        converged = step_mm < options.step_tolerance_mm;
        break;
      }
      if (step_mm < options.step_tolerance_mm) {  // no decrease, but no room left either
        converged = true;
        break;
      }
      mu *= 4.0;
    }
  }
  if (!converged) {
    throw CalibError(CalibErrorKind::kNotConverged, "joint base + tool solve did not converge in " +
                                                        std::to_string(options.max_iterations) +
                                                        " iterations");
  }

  // Re-orthonormalise (repeated products drift by ~1e-16 per step).
  Eigen::Quaterniond qb(s.R_b);
  qb.normalize();
  if (qb.w() < 0.0) qb.coeffs() = -qb.coeffs();
  out.q_tracker_robot = qb;
  out.T_tracker_robot.linear() = qb.toRotationMatrix();
  out.T_tracker_robot.translation() = s.t_b;
  out.p_flange_tool_mm = s.t;
  out.iterations = it;

  double sse = 0.0;
  double wsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d r = -problem.residual(s, i);  // measured - predicted
    out.residual_vectors_mm.push_back(r);
    out.residuals_mm.push_back(r.norm());
    out.max_mm = std::max(out.max_mm, r.norm());
    sse += problem.weight(i) * r.squaredNorm();
    wsum += problem.weight(i);
  }
  out.rms_mm = std::sqrt(sse / wsum);
  const double dof = 3.0 * static_cast<double>(n) - 9.0;
  out.sigma_mm = dof > 0.0 ? std::sqrt(sse / dof) : 0.0;
  problem.normal_equations(s, H, g);
  out.covariance = out.sigma_mm * out.sigma_mm * H.ldlt().solve(Mat9::Identity());
  const Vec9 sd = out.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.std_rotation_rad = sd.head<3>();
  out.std_translation_mm = sd.segment<3>(3);
  out.std_p_flange_tool_mm = sd.tail<3>();
  return out;
}

}  // namespace cellbench::calib
