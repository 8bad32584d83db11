#include "cellbench/daemon/path_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "calibration_eigen.hpp"
#include "cellbench/calib/pose_interpolation.hpp"
#include "observation_streams.hpp"

namespace cellbench::daemon {
namespace {

/// Distance of p from the segment [a, b] (a point when a == b).
double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * d)).norm();
}

struct DistanceStats {
  double max = 0.0;
  double sum_sq = 0.0;
  double sum = 0.0;
  std::size_t n = 0;
  void add(double d) {
    max = std::max(max, d);
    sum_sq += d * d;
    sum += d;
    ++n;
  }
  [[nodiscard]] nlohmann::json json() const {
    if (n == 0)
      return {{"max_mm", nullptr}, {"rms_mm", nullptr}, {"mean_mm", nullptr}, {"samples", 0}};
    return {{"max_mm", max},
            {"rms_mm", std::sqrt(sum_sq / double(n))},
            {"mean_mm", sum / double(n)},
            {"samples", n}};
  }
};

}  // namespace

nlohmann::json path_metrics(const CellCalibration& calibration,
                            const std::array<double, 3>& start_robot_mm,
                            const std::array<double, 3>& end_robot_mm,
                            const std::vector<RobotObservation>& robot,
                            const std::vector<TrackerObservation>& tracker, double latency_s) {
  if (!std::isfinite(latency_s)) throw std::invalid_argument("path metrics: latency is not finite");
  const Eigen::Vector3d a = detail::vec(start_robot_mm);
  const Eigen::Vector3d b = detail::vec(end_robot_mm);
  if (!a.allFinite() || !b.allFinite()) {
    throw std::invalid_argument("path metrics: commanded start or end is not finite");
  }
  const std::int64_t origin = !robot.empty()     ? robot.front().t_host_us
                              : !tracker.empty() ? tracker.front().t_host_us
                                                 : 0;
  const detail::StampedPoints r = detail::robot_marker_stream(calibration, robot, origin);
  const detail::StampedPoints t =
      detail::tracker_stream(calibration, tracker, origin, latency_s, true);
  const double gap = detail::interpolation_gap_s(r);

  DistanceStats command;
  DistanceStats vs_robot;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d p = t.p_mm.col(static_cast<Eigen::Index>(i));
    command.add(segment_distance(p, a, b));
    if (r.size() >= 2) {
      if (const auto q = calib::point_at(r.t_s, r.p_mm, t.t_s[i], gap))
        vs_robot.add((p - *q).norm());
    }
  }
  return {{"samples", t.size()},
          {"vs_command", command.json()},
          {"vs_robot", vs_robot.json()},
          {"length_mm", (b - a).norm()},
          {"duration_s", r.size() >= 2 ? r.t_s.back() - r.t_s.front() : 0.0},
          {"latency_s", latency_s}};
}

}  // namespace cellbench::daemon
