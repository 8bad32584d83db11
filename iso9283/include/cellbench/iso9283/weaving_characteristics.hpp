#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::iso9283 {

/// The commanded weave superimposed on a linear path (11.1).
struct WeaveCommand {
  double amplitude_mm = 0.0;  ///< stroke S_c, as an amplitude (half the peak-to-peak width)
  double frequency_hz = 0.0;  ///< F_c
  Eigen::Vector3d direction =
      Eigen::Vector3d::UnitY();  ///< weave direction (made perpendicular to the path)
};

/// Choices for WS/WF [U: exact formulas]; results echo them.
struct WeavingOptions {
  /// Samples whose projection on the base line lies within this fraction of its length from either
  /// end are ignored (start and stop of the weave).
  double margin_fraction = 0.1;
  /// Half-waves are delimited with hysteresis: the lateral deviation must pass -/+ this fraction of
  /// the commanded amplitude to start the next half-wave (noise does not create half-waves).
  double hysteresis_fraction = 0.5;
};

struct WeavingCycle {
  int cycle = 0;
  std::size_t half_waves = 0;  ///< complete half-waves used
  double stroke_mm = 0.0;      ///< mean peak |lateral deviation| of the complete half-waves
  double frequency_hz = 0.0;   ///< 1 / (2 * mean half-period)
};

struct WeavingReport {
  std::vector<WeavingCycle> cycles;
  double S_c_mm = 0.0;
  double F_c_hz = 0.0;
  double S_mean_mm = 0.0;
  double F_mean_hz = 0.0;
  double WS_pct = 0.0;  ///< (S_mean - S_c) / S_c * 100
  double WF_pct = 0.0;  ///< (F_mean - F_c) / F_c * 100
};

/// Weaving stroke and frequency errors of a weave about the line from_mm -> to_mm. The lateral
/// deviation is the component of (p - line) along the weave direction. Throws Iso9283Error if a
/// cycle has fewer than 3 hysteresis crossings (less than one full weave) in the window.
[[nodiscard]] WeavingReport analyze_weaving(const Eigen::Vector3d& from_mm,
                                            const Eigen::Vector3d& to_mm, const WeaveCommand& weave,
                                            const std::vector<Trajectory>& cycles,
                                            const WeavingOptions& options = {});

}  // namespace cellbench::iso9283
