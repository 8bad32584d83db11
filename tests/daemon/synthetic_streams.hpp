#pragma once
// Seeded synthetic robot (RSI, 250 Hz) and tracker (60 Hz) streams of one motion for the daemon's
// path, validation and latency components. The marker follows `path(t)` (base frame, mm) with a
// cosine speed profile per segment; the robot reports the flange pose that puts the calibration's
// marker there (plus an optional report error), the tracker sees the truth through the true
// registration, stamped `latency_s` late (the tracker frame stamped t shows the robot at t - L).

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"
#include "synthetic_measurements.hpp"

namespace cellbench::daemon::test {

/// Piecewise-linear polyline through `corners`, each segment traversed in `segment_s` with a
/// cosine speed profile (rest at every corner); holds the ends outside [0, duration].
struct Polyline {
  std::vector<Eigen::Vector3d> corners;
  double segment_s = 1.0;

  [[nodiscard]] double duration_s() const {
    return segment_s * static_cast<double>(corners.size() - 1);
  }
  [[nodiscard]] Eigen::Vector3d at(double t) const {
    if (t <= 0.0) return corners.front();
    if (t >= duration_s()) return corners.back();
    const auto k = static_cast<std::size_t>(t / segment_s);
    const double u = (t - static_cast<double>(k) * segment_s) / segment_s;
    const double s = 0.5 * (1.0 - std::cos(3.14159265358979323846 * u));
    return corners[k] + s * (corners[k + 1] - corners[k]);
  }
};

struct StreamSpec {
  std::uint64_t seed = 1;
  double latency_s = 0.0;
  double tracker_noise_mm = 0.005;
  double robot_hz = 250.0;
  double tracker_hz = 60.0;
  double pad_s = 0.5;                  ///< stationary time before and after the motion
  std::int64_t t0_us = 1'000'000'000;  ///< host time of path time 0
  /// The true marker = path + this (e.g. a lateral path error); the robot reports the path itself
  /// when `robot_reports_truth` is false, else the true marker.
  Eigen::Vector3d true_offset_mm = Eigen::Vector3d::Zero();
  bool robot_reports_truth = true;
  int invisible_every = 0;  ///< every n-th tracker frame MISSING (0 = none)
};

struct Streams {
  std::vector<RobotObservation> robot;
  std::vector<TrackerObservation> tracker;
};

inline Streams make_streams(const Polyline& path, const CellCalibration& truth_cal,
                            const StreamSpec& spec) {
  Streams s;
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d R = nominal_orientation();
  const Eigen::Vector3d tool = v3(truth_cal.p_flange_tool_mm);
  const double t_begin = -spec.pad_s;
  const double t_end = path.duration_s() + spec.pad_s;
  std::uint64_t ipoc = 1000;
  for (double t = t_begin; t <= t_end; t += 1.0 / spec.robot_hz) {
    const Eigen::Vector3d marker =
        path.at(t) + (spec.robot_reports_truth ? spec.true_offset_mm : Eigen::Vector3d::Zero());
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    F.linear() = R;
    F.translation() = marker - R * tool;
    RobotObservation o;
    o.t_host_us = spec.t0_us + static_cast<std::int64_t>(std::llround(t * 1e6));
    o.ipoc = ipoc++;
    o.pose_robot = kuka_pose(F);
    o.pose_cmd_robot = o.pose_robot;
    s.robot.push_back(o);
  }
  std::uint64_t frame = 0;
  const Eigen::Isometry3d T = iso(truth_cal);
  for (double t = t_begin + 0.3 / spec.tracker_hz; t <= t_end; t += 1.0 / spec.tracker_hz) {
    TrackerObservation o;
    o.t_host_us = spec.t0_us + static_cast<std::int64_t>(std::llround(t * 1e6));
    o.t_recv_us = o.t_host_us + 3000;
    o.frame = frame++;
    o.visible =
        spec.invisible_every == 0 || frame % static_cast<std::uint64_t>(spec.invisible_every) != 0;
    const Eigen::Vector3d p = T * (path.at(t - spec.latency_s) + spec.true_offset_mm) +
                              spec.tracker_noise_mm * Eigen::Vector3d(g(rng), g(rng), g(rng));
    o.p_tracker_mm = o.visible ? a3(p) : std::array<double, 3>{0.0, 0.0, 0.0};
    o.rms_mm = 0.01;
    s.tracker.push_back(o);
  }
  return s;
}

}  // namespace cellbench::daemon::test
