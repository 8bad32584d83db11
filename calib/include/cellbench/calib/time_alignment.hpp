#pragma once

#include <Eigen/Core>
#include <span>

namespace cellbench::calib {

struct TimeAlignmentOptions {
  /// Latencies searched: [-max_lag_s, max_lag_s].
  double max_lag_s = 0.2;
  /// Common resampling grid step (s); finer than either stream's period.
  double grid_dt_s = 0.0005;
  /// Width of the box filter applied to both speed signals (s); suppresses the differentiated
  /// tracker noise. The same filter on both streams shifts neither.
  double smoothing_s = 0.02;
  /// Minimum peak-to-peak speed variation (mm/s) of each stream: a constant-speed or resting
  /// stream carries no timing information.
  double min_speed_variation_mm_s = 1.0;
  /// Samples further apart than this (s) are a dropout: the speed is not formed across it.
  double max_gap_s = 0.1;
};

struct TimeAlignmentResult {
  /// Tracker stamps lag robot stamps by this much: the tracker sample stamped t belongs to robot
  /// time t - latency_s.
  double latency_s = 0.0;
  /// Normalised cross-correlation at the peak (1 = identical speed profiles).
  double peak_correlation = 0.0;
  /// Overlapping duration used (s).
  double overlap_s = 0.0;
};

/// Estimates the latency between a robot stream and a tracker stream of the same point (robot TCP
/// in the base frame, LED in the tracker frame) from their speed profiles |v(t)|, which no rigid
/// frame change alters, so no calibration is needed first. Speeds are taken by finite differences
/// at each stream's own rate (stamped at interval midpoints), resampled linearly onto a common
/// grid, box-smoothed, normalised, cross-correlated over the lag window, and the peak refined by a
/// parabola through its three neighbours.
///
/// Stamps (s) must be strictly increasing, one per point column (mm). Throws CalibError:
/// kInvalidInput for bad sizes/stamps or too short an overlap; kDegenerate when a stream's speed
/// does not vary (no timing information) or the peak sits on the edge of the lag window.
[[nodiscard]] TimeAlignmentResult estimate_latency(
    std::span<const double> robot_stamps_s, const Eigen::Ref<const Eigen::Matrix3Xd>& robot_mm,
    std::span<const double> tracker_stamps_s, const Eigen::Ref<const Eigen::Matrix3Xd>& tracker_mm,
    const TimeAlignmentOptions& options = {});

}  // namespace cellbench::calib
