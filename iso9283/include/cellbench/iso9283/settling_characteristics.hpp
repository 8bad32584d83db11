#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::iso9283 {

/// How per-cycle values are combined over the (3) cycles [U: ISO recollection: mean for t].
enum class CycleCombination { kMean, kMax };

/// Parameters of 7.4 / 7.5 / 9 the standard leaves to the tester; every result echoes them.
struct SettlingOptions {
  /// Radius of the limit band around the final attained position (mm). ISO: RP or the
  /// manufacturer's value; Annex A comparison tests use 0.1, 0.5 or 1.0 mm.
  double band_mm = 0.1;
  /// The final attained position is the mean of the samples in the last `final_window_s`.
  double final_window_s = 0.2;
  CycleCombination time_combination = CycleCombination::kMean;
  CycleCombination overshoot_combination = CycleCombination::kMax;
};

/// Stabilisation time (7.4) and overshoot (7.5) of one approach.
struct SettlingResult {
  Eigen::Vector3d final_mm = Eigen::Vector3d::Zero();
  double t_first_entry_s = 0.0;       ///< first entry into the band (interpolated)
  double t_settled_s = 0.0;           ///< last entry into the band, after which it stays inside
  double stabilisation_time_s = 0.0;  ///< t_settled - t_first_entry
  /// Largest distance from the final position after the first entry, if the MP leaves the band
  /// again; 0 when it never leaves [U: exact rule].
  double overshoot_mm = 0.0;
};

/// Minimum posing time (9) of one step.
struct PosingTimeResult {
  double t_leave_s = 0.0;    ///< the MP leaves the band around the start position (interpolated)
  double t_settled_s = 0.0;  ///< stabilised at the target (as in SettlingResult)
  double posing_time_s = 0.0;
  double step_mm = 0.0;  ///< |final - start|
};

/// Combination over cycles.
struct SettlingSummary {
  std::size_t cycles = 0;
  double stabilisation_time_s = 0.0;
  double overshoot_mm = 0.0;
};

/// `approach` runs from somewhere on the way to the pose until the end of the dwell. Throws
/// Iso9283Error if fewer than 2 samples, the final window is empty, or the MP is outside the band
/// at the last sample (it never settled).
[[nodiscard]] SettlingResult analyze_settling(const Trajectory& approach,
                                              const SettlingOptions& options = {});

/// `move` starts in the stationary state before the step and ends stabilised after it; the start
/// position is the first sample.
[[nodiscard]] PosingTimeResult analyze_posing_time(const Trajectory& move,
                                                   const SettlingOptions& options = {});

[[nodiscard]] SettlingSummary combine(const std::vector<SettlingResult>& cycles,
                                      const SettlingOptions& options = {});

/// The step series of clause 9 (Table 19): displacements of each step along x, y and z (mm):
/// -10, +20, -50, +100, -200, +500, -1000.
[[nodiscard]] std::vector<double> minimum_posing_time_steps_mm();

}  // namespace cellbench::iso9283
