#pragma once

#include <memory>
#include <nlohmann/json.hpp>  // OnlineUpdate holds a json by value
#include <string>

#include "cellbench/calib/drift_monitor.hpp"
#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/stationary_measurement.hpp"

namespace cellbench::daemon {

struct OnlineMonitorOptions {
  double forgetting = 0.0;  ///< 0: exact window of `window` poses; else exponential forgetting λ
  int window = 50;
  /// Expected per-axis scatter (mm) of a stationary measurement about the stored calibration
  /// (tracker noise of the averaged window plus robot repeatability). The innovation scale is
  /// sqrt(max(noise_mm², rms²/3) + tre²/3) with the start calibration's rms_mm and tre_mm, so a
  /// calibration that fitted its poses only to 0.1 mm is not called drifted at 0.05 mm.
  double noise_mm = 0.02;
  /// The drift test on d² = |innovation|² / scale² (χ²(3) without drift): CUSUM and run test.
  calib::DriftMonitorOptions drift{};
};

/// What one stationary measurement did to the online calibration.
struct OnlineUpdate {
  double innovation_mm = 0.0;  ///< |tracker - predicted by the start calibration| before the update
  double chi2 = 0.0;           ///< normalised innovation d² (χ²(3) without drift)
  bool alarm = false;          ///< the drift test fired on this update (once per episode)
  std::string reason;          ///< why, for the alarm notification and the log ("" without alarm)
  /// {"updates":n, "poses":pairs in the online fit, "online_valid":bool, "rms_mm":online fit rms or
  /// null, "t_shift_mm":[..] and "rot_shift_deg": online fit vs the start at the centroid of the
  /// fitted robot points (zeros until valid), "innovation_mm", "d2", "cusum", "scale_mm",
  /// "alarm":bool, "alarm_at": update number of the first alarm or null}
  nlohmann::json state;
};

/// Online calibration during runs. Every stationary measurement (marker from the robot-reported
/// flange pose with the start calibration's tool vs the tracker mean) is
///  1. compared with the start calibration: the innovation feeds a calib::DriftMonitor; an alarm
///     means the stored calibration no longer holds (tracker or robot base moved, mount slipped);
///     the alarm is sticky: alarmed() stays true, OnlineUpdate::alarm is true once;
///  2. added to a calib::OnlineRegistration (window or forgetting) whose fit shows how far the
///     cell has moved (state "t_shift_mm", "rot_shift_deg") and is current().
/// The tool offset is not re-estimated online (a single marker at few poses cannot tell it).
class OnlineCalibrationMonitor {
 public:
  /// Throws std::invalid_argument for forgetting outside [0, 1], window < 3 (with forgetting 0)
  /// or a noise_mm that is not positive.
  OnlineCalibrationMonitor(const CellCalibration& start, OnlineMonitorOptions options);
  ~OnlineCalibrationMonitor();
  OnlineCalibrationMonitor(const OnlineCalibrationMonitor&) = delete;
  OnlineCalibrationMonitor& operator=(const OnlineCalibrationMonitor&) = delete;

  OnlineUpdate update(const StationaryMeasurement& m);
  [[nodiscard]] bool alarmed() const;
  /// The current online estimate (valid after 3 non-collinear poses; else the start): the online
  /// registration with the start's tool, rms_mm of the online fit, and its std/TRE (at the
  /// centroid of the fitted points) from calib::registration_covariance with the innovation scale.
  [[nodiscard]] CellCalibration current() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::daemon
