#pragma once
// Private helpers: robot and tracker observation streams as stamped point sets for the calib
// library (pose_interpolation, time_alignment). Stamps are seconds relative to an origin (host µs)
// so that the doubles keep sub-microsecond resolution.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "calibration_eigen.hpp"
#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"

namespace cellbench::daemon::detail {

struct StampedPoints {
  std::vector<double> t_s;
  Eigen::Matrix3Xd p_mm;
  [[nodiscard]] std::size_t size() const { return t_s.size(); }
};

inline double seconds(std::int64_t t_us, std::int64_t origin_us) {
  return static_cast<double>(t_us - origin_us) * 1e-6;
}

/// Keeps points with strictly increasing stamps (a repeated or out-of-order stamp is dropped).
inline StampedPoints make_stream(const std::vector<double>& t,
                                 const std::vector<Eigen::Vector3d>& p) {
  StampedPoints s;
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (keep.empty() || t[i] > t[keep.back()]) keep.push_back(i);
  }
  s.p_mm.resize(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) {
    s.t_s.push_back(t[keep[k]]);
    s.p_mm.col(static_cast<Eigen::Index>(k)) = p[keep[k]];
  }
  return s;
}

/// The robot-reported marker position (RIst flange pose with the calibrated tool), base frame.
inline StampedPoints robot_marker_stream(const CellCalibration& c,
                                         const std::vector<RobotObservation>& robot,
                                         std::int64_t origin_us) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (const RobotObservation& o : robot) {
    t.push_back(seconds(o.t_host_us, origin_us));
    p.push_back(vec(c.p_robot_marker(o.pose_robot)));
  }
  return make_stream(t, p);
}

/// Visible tracker frames, either in the tracker frame or mapped into the robot base frame, stamped
/// in robot time (tracker stamp - latency_s).
inline StampedPoints tracker_stream(const CellCalibration& c,
                                    const std::vector<TrackerObservation>& tracker,
                                    std::int64_t origin_us, double latency_s, bool to_robot) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (const TrackerObservation& o : tracker) {
    if (!o.visible) continue;
    t.push_back(seconds(o.t_host_us, origin_us) - latency_s);
    p.push_back(to_robot ? vec(c.p_robot_from_tracker(o.p_tracker_mm)) : vec(o.p_tracker_mm));
  }
  return make_stream(t, p);
}

/// Largest gap the robot stream may be interpolated across: 10 median sample periods.
inline double interpolation_gap_s(const StampedPoints& s) {
  if (s.size() < 2) return 0.0;
  std::vector<double> dt;
  for (std::size_t i = 1; i < s.size(); ++i) dt.push_back(s.t_s[i] - s.t_s[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return 10.0 * dt[dt.size() / 2];
}

/// Per-axis statistics of a set of error vectors.
struct AxisStats {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_abs = Eigen::Vector3d::Zero();
  double max_norm = 0.0;
  double sum_norm_sq = 0.0;
  std::size_t n = 0;

  void add(const Eigen::Vector3d& e) {
    sum += e;
    sum_sq += e.cwiseProduct(e);
    max_abs = max_abs.cwiseMax(e.cwiseAbs());
    max_norm = std::max(max_norm, e.norm());
    sum_norm_sq += e.squaredNorm();
    ++n;
  }
  [[nodiscard]] Eigen::Vector3d mean() const { return n ? Eigen::Vector3d(sum / double(n)) : sum; }
  [[nodiscard]] Eigen::Vector3d rms() const {
    return n ? Eigen::Vector3d((sum_sq / double(n)).cwiseSqrt()) : sum_sq;
  }
  [[nodiscard]] double rms_norm() const { return n ? std::sqrt(sum_norm_sq / double(n)) : 0.0; }
};

}  // namespace cellbench::daemon::detail
