#include "cellbench/calib/online_registration.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>
#include <utility>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

OnlineRegistration::OnlineRegistration(OnlineRegistrationOptions options) : options_(options) {
  if (!(options_.forgetting_factor > 0.0 && options_.forgetting_factor <= 1.0)) {
    throw CalibError(CalibErrorKind::kInvalidInput, "forgetting factor must be in (0, 1], got " +
                                                        std::to_string(options_.forgetting_factor));
  }
  if (options_.window > 0 && options_.forgetting_factor < 1.0) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "choose either a sliding window or a forgetting factor, not both");
  }
  if (options_.window > 0 && options_.window < 3) {
    throw CalibError(CalibErrorKind::kInvalidInput, "a sliding window needs at least 3 pairs");
  }
}

void OnlineRegistration::update(const Eigen::Vector3d& x, const Eigen::Vector3d& y, double w) {
  // Weighted Welford / co-moment update: C += w dx (y - ybar_new)^T.
  const double W = m_.weight_sum + w;
  const Eigen::Vector3d dx = x - m_.mean_source;
  const Eigen::Vector3d dy = y - m_.mean_target;
  m_.mean_source += (w / W) * dx;
  m_.mean_target += (w / W) * dy;
  m_.cross.noalias() += w * dx * (y - m_.mean_target).transpose();
  m_.source_scatter.noalias() += w * dx * (x - m_.mean_source).transpose();
  m_.target_sq += w * dy.dot(y - m_.mean_target);
  m_.weight_sum = W;
  ++m_.n;
}

void OnlineRegistration::downdate(const Pair& p) {
  if (m_.n <= 1) {
    m_ = CentredMoments{};
    return;
  }
  // Reverse of update: the means without p, then C -= w (x - xbar_without) (y - ybar_with)^T.
  const double W = m_.weight_sum - p.w;
  const Eigen::Vector3d mean_x = m_.mean_source - (p.w / W) * (p.x - m_.mean_source);
  const Eigen::Vector3d mean_y = m_.mean_target - (p.w / W) * (p.y - m_.mean_target);
  m_.cross.noalias() -= p.w * (p.x - mean_x) * (p.y - m_.mean_target).transpose();
  m_.source_scatter.noalias() -= p.w * (p.x - mean_x) * (p.x - m_.mean_source).transpose();
  m_.target_sq -= p.w * (p.y - mean_y).dot(p.y - m_.mean_target);
  m_.mean_source = mean_x;
  m_.mean_target = mean_y;
  m_.weight_sum = W;
  --m_.n;
  // Keep the scatter exactly symmetric.
  m_.source_scatter = 0.5 * (m_.source_scatter + m_.source_scatter.transpose()).eval();
}

void OnlineRegistration::rebuild() {
  m_ = CentredMoments{};
  for (const Pair& p : window_) update(p.x, p.y, p.w);
  downdates_ = 0;
}

void OnlineRegistration::add(const Eigen::Vector3d& p_robot_mm, const Eigen::Vector3d& p_tracker_mm,
                             double weight) {
  if (!p_robot_mm.allFinite() || !p_tracker_mm.allFinite()) {
    throw CalibError(CalibErrorKind::kInvalidInput, "pair is not finite (NaN or Inf)");
  }
  if (!(weight > 0.0) || !std::isfinite(weight)) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "weight " + std::to_string(weight) + " is not a positive finite number");
  }
  if (options_.forgetting_factor < 1.0) {
    // Scaling every weight by lambda leaves the means unchanged and scales the co-moments.
    const double l = options_.forgetting_factor;
    m_.weight_sum *= l;
    m_.cross *= l;
    m_.source_scatter *= l;
    m_.target_sq *= l;
  }
  if (options_.window > 0) {
    window_.push_back(Pair{p_robot_mm, p_tracker_mm, weight});
    if (window_.size() > options_.window) {
      const Pair leaving = window_.front();
      window_.pop_front();
      update(p_robot_mm, p_tracker_mm, weight);
      downdate(leaving);
      if (++downdates_ >= options_.rebuild_every) rebuild();
      return;
    }
  }
  update(p_robot_mm, p_tracker_mm, weight);
}

const RigidEstimate& OnlineRegistration::solve() {
  if (m_.n < 3) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "at least 3 point pairs are needed, got " + std::to_string(m_.n));
  }
  fit_ = solve_horn(m_, options_.registration);
  fit_moments_ = m_;
  // Per-axis noise from the eigenvalue SSE, weights counted as samples: sse / (3 W - 6).
  const double dof = 3.0 * m_.weight_sum - 6.0;
  fit_sigma_mm_ = dof > 0.0 ? std::sqrt(fit_->sse_mm2 / dof) : 0.0;
  return *fit_;
}

std::optional<Innovation> OnlineRegistration::innovation(
    const Eigen::Vector3d& p_robot_mm, const Eigen::Vector3d& p_tracker_mm) const {
  if (!fit_) return std::nullopt;
  const Eigen::Matrix3d R = fit_->T_tracker_robot.linear();
  Innovation out;
  out.residual_mm = p_tracker_mm - fit_->T_tracker_robot * p_robot_mm;
  const double sigma =
      options_.measurement_sigma_mm > 0.0 ? options_.measurement_sigma_mm : fit_sigma_mm_;
  const double s2 = std::max(sigma * sigma, 1e-24);
  // Prediction covariance: rotation about the centroid plus the centroid's own uncertainty.
  const Eigen::Matrix3d C = R * fit_moments_.source_scatter * R.transpose();
  const Eigen::Matrix3d inertia = C.trace() * Eigen::Matrix3d::Identity() - C;
  const Eigen::Matrix3d D = skew(R * (p_robot_mm - fit_moments_.mean_source));
  const Eigen::Matrix3d cov_pred = s2 * (D * inertia.ldlt().solve(D.transpose()) +
                                         Eigen::Matrix3d::Identity() / fit_moments_.weight_sum);
  const Eigen::Matrix3d S = s2 * Eigen::Matrix3d::Identity() + cov_pred;
  out.d2 = out.residual_mm.dot(S.ldlt().solve(out.residual_mm));
  return out;
}

void OnlineRegistration::reset() {
  m_ = CentredMoments{};
  window_.clear();
  downdates_ = 0;
  fit_.reset();
  fit_moments_ = CentredMoments{};
  fit_sigma_mm_ = 0.0;
}

}  // namespace cellbench::calib
