#pragma once

#include <optional>

#include "cellbench/kuka/kuka_pose.hpp"

namespace cellbench::sim_krc {

/// The robot's true pose at one simulated instant (robot base frame, $ROBROOT).
struct TruthSample {
  double t_sim_s = 0.0;
  kuka::KukaPose T_robot_flange;  ///< true flange pose
  kuka::KukaPose T_robot_tcp;     ///< true TCP pose with the active tool
};

/// Thread-safe read access to the simulated robot's ground-truth motion, for a simulated tracker
/// in the same process (cellbench-sim runs both). Times are simulated seconds of the shared
/// SimClock.
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  /// Simulated time now.
  virtual double now_s() const = 0;
  /// The true pose at `t_sim_s`, interpolated between simulation steps; nullopt if `t_sim_s` is
  /// outside the kept history (the last 60 s) or not yet simulated.
  virtual std::optional<TruthSample> truth_at(double t_sim_s) const = 0;
};

}  // namespace cellbench::sim_krc
