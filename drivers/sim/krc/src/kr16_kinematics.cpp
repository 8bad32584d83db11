#include "cellbench/sim_krc/kr16_kinematics.hpp"

#include <Eigen/Dense>
#include <array>
#include <Eigen/Geometry>
#include <cmath>

#include "pose_math.hpp"

namespace cellbench::sim_krc {
namespace {

constexpr double kDeg = detail::kDegToRad;

using detail::to_iso;
using detail::to_pose;

using Jacobian = Eigen::Matrix<double, 6, 6>;

/// TCP pose for axis values q [deg]; with `J`, also the geometric Jacobian of the TCP in the units
/// of pose_error(): mm per deg for the position rows, 1000 x rad per deg for the orientation rows.
Eigen::Isometry3d fk_iso(const Kr16Parameters& P, const kuka::JointsDeg& q,
                         Jacobian* J = nullptr) {
  // Modified DH, Rx(alpha) Tx(a) Rz(theta) Tz(d), written out: this runs several times per
  // simulation step (and per IK iteration), so it avoids building each factor.
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
  std::array<Eigen::Vector3d, 6> axis, on_axis;  // joint k's axis z_k and a point on it
  for (std::size_t i = 0; i < 6; ++i) {
    const DhJoint& j = P.joints[i];
    const double theta = (j.sign * q[i] + j.theta_offset_deg) * kDeg;
    const double alpha = j.alpha_deg * kDeg;
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = std::cos(alpha), sa = std::sin(alpha);
    A << ct, -st, 0.0, j.a_mm,             //
        ca * st, ca * ct, -sa, -sa * j.d_mm,  //
        sa * st, sa * ct, ca, ca * j.d_mm,    //
        0.0, 0.0, 0.0, 1.0;
    T = T * A;
    axis[i] = T.block<3, 1>(0, 2);
    on_axis[i] = T.block<3, 1>(0, 3);  // Tz(d) moves along the axis
  }
  Eigen::Isometry3d out;
  out.matrix() = T;
  out = out * to_iso(P.flange_tcp);
  if (J != nullptr) {
    const Eigen::Vector3d p_tcp = out.translation();
    for (std::size_t k = 0; k < 6; ++k) {
      const double s = P.joints[k].sign * kDeg;
      const auto c = static_cast<Eigen::Index>(k);
      J->block<3, 1>(0, c) = axis[k].cross(p_tcp - on_axis[k]) * s;
      J->block<3, 1>(3, c) = axis[k] * (s * 1000.0);
    }
  }
  return out;
}

Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& target,
                                       const Eigen::Isometry3d& current) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd aa(target.linear() * current.linear().transpose());
  // Orientation error weighted so 1 rad ~ 1000 mm: both matter at the flange.
  e.tail<3>() = aa.axis() * aa.angle() * 1000.0;
  return e;
}

}  // namespace

Kr16Parameters Kr16Parameters::nominal() {
  Kr16Parameters p;
  // alpha_{i-1}, a_{i-1}, d_i, theta offset, sign, limits (KR 16 arc HW, kinematics.md).
  p.joints[0] = {0.0, 0.0, 675.0, 0.0, -1.0, -185.0, 185.0};
  p.joints[1] = {-90.0, 260.0, 0.0, 0.0, 1.0, -155.0, 35.0};
  p.joints[2] = {0.0, 680.0, 0.0, -90.0, 1.0, -120.0, 154.0};
  p.joints[3] = {-90.0, 170.0, 675.0, 0.0, -1.0, -165.0, 165.0};
  p.joints[4] = {90.0, 0.0, 0.0, 0.0, 1.0, -130.0, 130.0};
  p.joints[5] = {-90.0, 0.0, 200.0, 180.0, -1.0, -350.0, 350.0};
  return p;
}

Kr16Kinematics::Kr16Kinematics(const Kr16Parameters& params) : params_(params) {}

kuka::KukaPose Kr16Kinematics::forward(const kuka::JointsDeg& q_deg) const {
  return to_pose(fk_iso(params_, q_deg));
}

bool Kr16Kinematics::within_limits(const kuka::JointsDeg& q) const {
  for (std::size_t i = 0; i < 6; ++i) {
    if (q[i] < params_.joints[i].min_deg || q[i] > params_.joints[i].max_deg) return false;
  }
  return true;
}

std::optional<kuka::JointsDeg> Kr16Kinematics::solve_from(const kuka::KukaPose& tcp,
                                                          const kuka::JointsDeg& seed) const {
  // Damped least squares with the geometric Jacobian, the damping adapted (x0.3 after a step that
  // reduces the error, x10 after one that does not). It starts nearly undamped (Gauss-Newton):
  // from a nearby seed (the previous interpolation step of a LIN motion, every simulation step)
  // that converges in one or two iterations; from a far seed (a standard pose) the first steps
  // fail and raise the damping, and it converges in tens.
  const Eigen::Isometry3d target = to_iso(tcp);
  kuka::JointsDeg q = seed;
  double lambda = 1e-4;
  for (int it = 0; it < 200; ++it) {
    Jacobian J;
    const Eigen::Isometry3d cur = fk_iso(params_, q, &J);
    const Eigen::Matrix<double, 6, 1> e = pose_error(target, cur);
    if (e.head<3>().norm() < 1e-7 && e.tail<3>().norm() < 1e-6) {
      // Bring revolute values into their limits by whole turns where possible.
      for (std::size_t k = 0; k < 6; ++k) {
        q[k] = std::remainder(q[k], 360.0);
        if (q[k] < params_.joints[k].min_deg) q[k] += 360.0;
        if (q[k] > params_.joints[k].max_deg) q[k] -= 360.0;
      }
      return within_limits(q) ? std::optional(q) : std::nullopt;
    }
    const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
    const Eigen::Matrix<double, 6, 1> dq =
        J.transpose() * (JJt + lambda * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(e);
    kuka::JointsDeg qn = q;
    for (std::size_t k = 0; k < 6; ++k)
      qn[k] += std::clamp(dq(static_cast<Eigen::Index>(k)), -20.0, 20.0);
    const double en = pose_error(target, fk_iso(params_, qn)).norm();
    if (en < e.norm()) {
      q = qn;
      lambda = std::max(lambda * 0.3, 1e-9);
    } else {
      lambda *= 10.0;
      if (lambda > 1e9) break;
    }
  }
  return std::nullopt;
}

std::optional<kuka::JointsDeg> Kr16Kinematics::inverse(const kuka::KukaPose& tcp,
                                                       const kuka::JointsDeg& seed) const {
  if (auto q = solve_from(tcp, seed)) return q;
  static constexpr kuka::JointsDeg kSeeds[] = {{0, -90, 90, 0, 0, 0},
                                               {0, -60, 100, 0, 40, 0},
                                               {0, -100, 60, 0, -30, 0},
                                               {30, -80, 80, 10, 30, -10},
                                               {-30, -80, 80, -10, 30, 10}};
  for (const auto& s : kSeeds) {
    if (auto q = solve_from(tcp, s)) return q;
  }
  return std::nullopt;
}

}  // namespace cellbench::sim_krc
