#pragma once

#include <memory>
#include <vector>

#include "cellbench/sim_tracker/truth_source.hpp"

namespace cellbench::sim_tracker {

/// A TCP trajectory from timed waypoints: linear in position, slerp in orientation, held at the
/// ends or repeated (`loop`). Immutable after construction, so safe to share between threads.
class ScriptedTrajectory final : public TruthSource {
 public:
  struct Waypoint {
    double t_s = 0.0;
    Pose T_robot_tcp;
  };

  /// Waypoints must have strictly increasing times (throws std::invalid_argument otherwise).
  explicit ScriptedTrajectory(std::vector<Waypoint> waypoints, bool loop = false);

  /// A constant pose.
  static std::unique_ptr<ScriptedTrajectory> hold(const Pose& T_robot_tcp);
  /// A horizontal circle of `radius_mm` around `center_mm`, one turn per `period_s`, tool
  /// pointing down (rotated 180 deg about x), sampled at 64 waypoints and looped.
  static std::unique_ptr<ScriptedTrajectory> circle(const std::array<double, 3>& center_mm,
                                                    double radius_mm, double period_s);

  [[nodiscard]] Pose T_robot_tcp(double t_s) const override;

 private:
  std::vector<Waypoint> waypoints_;
  bool loop_;
};

}  // namespace cellbench::sim_tracker
