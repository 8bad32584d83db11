#include "cellbench/sim_tracker/scripted_trajectory.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cellbench::sim_tracker {

ScriptedTrajectory::ScriptedTrajectory(std::vector<Waypoint> waypoints, bool loop)
    : waypoints_(std::move(waypoints)), loop_(loop) {
  if (waypoints_.empty()) throw std::invalid_argument("a trajectory needs at least one waypoint");
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    if (!(waypoints_[i].t_s > waypoints_[i - 1].t_s)) {
      throw std::invalid_argument("waypoint times must increase strictly (waypoint " +
                                  std::to_string(i) + ")");
    }
  }
}

std::unique_ptr<ScriptedTrajectory> ScriptedTrajectory::hold(const Pose& T_robot_tcp) {
  return std::make_unique<ScriptedTrajectory>(std::vector<Waypoint>{{0.0, T_robot_tcp}});
}

std::unique_ptr<ScriptedTrajectory> ScriptedTrajectory::circle(
    const std::array<double, 3>& center_mm, double radius_mm, double period_s) {
  constexpr int kSteps = 64;
  std::vector<Waypoint> w;
  for (int i = 0; i <= kSteps; ++i) {
    const double a = 2.0 * M_PI * i / kSteps;
    Waypoint p;
    p.t_s = period_s * i / kSteps;
    p.T_robot_tcp.q = {0.0, 1.0, 0.0, 0.0};
    p.T_robot_tcp.p_mm = {center_mm[0] + radius_mm * std::cos(a),
                          center_mm[1] + radius_mm * std::sin(a), center_mm[2]};
    w.push_back(p);
  }
  return std::make_unique<ScriptedTrajectory>(std::move(w), true);
}

Pose ScriptedTrajectory::T_robot_tcp(double t_s) const {
  if (waypoints_.size() == 1) return waypoints_.front().T_robot_tcp;
  const double t0 = waypoints_.front().t_s;
  const double t1 = waypoints_.back().t_s;
  if (loop_) {
    t_s = t0 + std::fmod(t_s - t0, t1 - t0);
    if (t_s < t0) t_s += t1 - t0;
  }
  if (t_s <= t0) return waypoints_.front().T_robot_tcp;
  if (t_s >= t1) return waypoints_.back().T_robot_tcp;
  const auto it = std::upper_bound(waypoints_.begin(), waypoints_.end(), t_s,
                                   [](double t, const Waypoint& w) { return t < w.t_s; });
  const Waypoint& b = *it;
  const Waypoint& a = *(it - 1);
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  Pose out;
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    out.p_mm[i] = a.T_robot_tcp.p_mm[i] + u * (b.T_robot_tcp.p_mm[i] - a.T_robot_tcp.p_mm[i]);
  }
  const Eigen::Quaterniond qa(a.T_robot_tcp.q[0], a.T_robot_tcp.q[1], a.T_robot_tcp.q[2],
                              a.T_robot_tcp.q[3]);
  const Eigen::Quaterniond qb(b.T_robot_tcp.q[0], b.T_robot_tcp.q[1], b.T_robot_tcp.q[2],
                              b.T_robot_tcp.q[3]);
  const Eigen::Quaterniond q = qa.normalized().slerp(u, qb.normalized());
  out.q = {q.w(), q.x(), q.y(), q.z()};
  return out;
}

}  // namespace cellbench::sim_tracker
