#include "cellbench/daemon/latency_estimator.hpp"

#include <cmath>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/time_alignment.hpp"
#include "observation_streams.hpp"

namespace cellbench::daemon {

std::optional<LatencyEstimate> estimate_latency(const CellCalibration& calibration,
                                                const std::vector<RobotObservation>& robot,
                                                const std::vector<TrackerObservation>& tracker,
                                                double max_lag_s, double min_peak) {
  if (robot.size() < 3 || tracker.size() < 3 || !(max_lag_s > 0.0)) return std::nullopt;
  const std::int64_t origin = robot.front().t_host_us;
  // Speed profiles do not depend on the frame: the robot marker in the base frame against the
  // tracker's raw marker positions (no calibration error enters the latency).
  const detail::StampedPoints r = detail::robot_marker_stream(calibration, robot, origin);
  const detail::StampedPoints t = detail::tracker_stream(calibration, tracker, origin, 0.0, false);
  if (r.size() < 3 || t.size() < 3) return std::nullopt;
  calib::TimeAlignmentOptions options;
  options.max_lag_s = max_lag_s;
  try {
    const calib::TimeAlignmentResult a =
        calib::estimate_latency(r.t_s, r.p_mm, t.t_s, t.p_mm, options);
    if (!std::isfinite(a.latency_s) || a.peak_correlation < min_peak) return std::nullopt;
    LatencyEstimate e;
    e.latency_s = a.latency_s;
    e.peak = a.peak_correlation;
    e.samples = static_cast<int>(t.size());
    e.overlap_s = a.overlap_s;
    return e;
  } catch (const calib::CalibError&) {
    return std::nullopt;  // too short, resting, constant speed, or the peak on the window edge
  }
}

}  // namespace cellbench::daemon
