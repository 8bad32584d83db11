#include "cellbench/daemon/validation_report.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "calibration_eigen.hpp"
#include "cellbench/calib/pose_interpolation.hpp"
#include "observation_streams.hpp"

namespace cellbench::daemon {
namespace {

using detail::arr;
using detail::AxisStats;
using detail::vec;

nlohmann::json stats_json(const AxisStats& s) {
  return {{"mean_mm", arr(s.mean())}, {"max_abs_mm", arr(s.max_abs)}, {"rms_mm", arr(s.rms())}};
}

bool within(const AxisStats& s, double tolerance_mm) {
  return s.n > 0 && s.max_abs.maxCoeff() <= tolerance_mm;
}

nlohmann::json path_json(const CellCalibration& c, const std::vector<RobotObservation>& robot,
                         const std::vector<TrackerObservation>& tracker, double latency_s,
                         double tolerance_mm, bool& pass) {
  const std::int64_t origin = !robot.empty()     ? robot.front().t_host_us
                              : !tracker.empty() ? tracker.front().t_host_us
                                                 : 0;
  const detail::StampedPoints r = detail::robot_marker_stream(c, robot, origin);
  const detail::StampedPoints t = detail::tracker_stream(c, tracker, origin, latency_s, true);
  const double gap = detail::interpolation_gap_s(r);
  AxisStats s;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto p = r.size() >= 2 ? calib::point_at(r.t_s, r.p_mm, t.t_s[i], gap) : std::nullopt;
    if (p) s.add(t.p_mm.col(static_cast<Eigen::Index>(i)) - *p);
  }
  nlohmann::json j = stats_json(s);
  j["samples"] = s.n;
  j["tracker_frames"] = tracker.size();
  j["robot_states"] = robot.size();
  j["max_norm_mm"] = s.max_norm;
  j["closure_mm"] = t.size() >= 2
                        ? nlohmann::json((t.p_mm.col(0) - t.p_mm.col(t.p_mm.cols() - 1)).norm())
                        : nlohmann::json(nullptr);
  j["closure_robot_mm"] =
      r.size() >= 2 ? nlohmann::json((r.p_mm.col(0) - r.p_mm.col(r.p_mm.cols() - 1)).norm())
                    : nlohmann::json(nullptr);
  pass = within(s, tolerance_mm);
  j["pass"] = pass;
  if (s.n == 0) j["problem"] = "no visible tracker frame inside the robot stream";
  return j;
}

}  // namespace

nlohmann::json validation_report(const CellCalibration& calibration,
                                 const std::vector<StationaryMeasurement>& held_out,
                                 const std::vector<RobotObservation>& path_robot,
                                 const std::vector<TrackerObservation>& path_tracker,
                                 double latency_s, double tolerance_mm) {
  if (!std::isfinite(tolerance_mm) || tolerance_mm <= 0.0) {
    throw std::invalid_argument("validation: tolerance " + std::to_string(tolerance_mm) +
                                " mm is not positive");
  }
  if (!std::isfinite(latency_s)) throw std::invalid_argument("validation: latency is not finite");
  const bool has_path = !path_robot.empty() || !path_tracker.empty();
  if (held_out.empty() && !has_path) {
    throw std::invalid_argument("validation: no held-out poses and no path to validate on");
  }

  nlohmann::json out;
  nlohmann::json poses = nlohmann::json::array();
  AxisStats s;
  for (const StationaryMeasurement& m : held_out) {
    const Eigen::Vector3d e = vec(calibration.p_robot_from_tracker(m.p_tracker_mm)) -
                              vec(calibration.p_robot_marker(m.pose_robot));
    s.add(e);
    poses.push_back({{"label", m.label}, {"error_mm", arr(e)}, {"error_norm_mm", e.norm()}});
  }
  out["poses"] = std::move(poses);
  out["per_axis"] = stats_json(s);
  out["max_norm_mm"] = s.max_norm;
  out["rms_norm_mm"] = s.rms_norm();
  const bool poses_pass = held_out.empty() || within(s, tolerance_mm);
  out["poses_pass"] = poses_pass;
  bool path_pass = true;
  if (has_path) {
    out["path"] =
        path_json(calibration, path_robot, path_tracker, latency_s, tolerance_mm, path_pass);
  }
  out["latency_s"] = latency_s;
  out["within_mm"] = tolerance_mm;
  out["pass"] = poses_pass && path_pass;
  return out;
}

}  // namespace cellbench::daemon
