#pragma once

#include <array>
#include <optional>

namespace cellbench::sim_tracker {

/// A rigid pose: unit quaternion (w, x, y, z) and translation in mm.
struct Pose {
  std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> p_mm{0.0, 0.0, 0.0};
};

/// Where the simulated tracker learns the true robot TCP: the pose T_robot_tcp (TCP in robot-base
/// coordinates) at simulation time t_s (seconds since the simulator started). A scripted
/// trajectory implements it now; the simulated KRC implements it once both are in one process.
/// Called from the simulator's I/O thread: implementations must be thread-safe.
class TruthSource {
 public:
  TruthSource() = default;
  TruthSource(const TruthSource&) = delete;
  TruthSource& operator=(const TruthSource&) = delete;
  TruthSource(TruthSource&&) = delete;
  TruthSource& operator=(TruthSource&&) = delete;
  virtual ~TruthSource() = default;

  [[nodiscard]] virtual Pose T_robot_tcp(double t_s) const = 0;
  /// The pose the tracker observes at `t_s`; nullopt when the source has no truth for that time
  /// (the simulated tracker then reports the robot's tools MISSING). Defaults to T_robot_tcp.
  [[nodiscard]] virtual std::optional<Pose> observe(double t_s) const { return T_robot_tcp(t_s); }
};

}  // namespace cellbench::sim_tracker
