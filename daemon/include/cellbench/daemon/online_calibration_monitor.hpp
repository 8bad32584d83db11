#pragma once

#include <memory>
#include <nlohmann/json.hpp>  // OnlineUpdate holds a json by value
#include <string>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/stationary_measurement.hpp"

namespace cellbench::daemon {

struct OnlineMonitorOptions {
  double forgetting = 0.0;  ///< 0: exact window of `window` poses; else exponential forgetting
  int window = 50;
  double noise_mm = 0.02;  ///< expected per-axis measurement noise (χ² innovation scale)
  double cusum_k = 0.5;    ///< drift test allowance (in σ units)
  double cusum_h = 8.0;    ///< drift test threshold (in σ units)
};

/// What one stationary measurement did to the online calibration.
struct OnlineUpdate {
  double innovation_mm = 0.0;  ///< |tracker - predicted| before the update
  double chi2 = 0.0;           ///< normalised innovation
  bool alarm = false;          ///< the drift test fired on this update (once per episode)
  std::string reason;          ///< why, for the alarm notification and the log
  nlohmann::json state;        ///< {"poses":n,"rms_mm":..,"t_shift_mm":[..],"rot_shift_deg":..,...}
};

/// Online calibration during runs: every stationary measurement updates a calib::
/// OnlineRegistration accumulator (started from the stored calibration) and a calib::
/// DriftMonitor on the innovation; an alarm means the stored calibration no longer holds.
class OnlineCalibrationMonitor {
 public:
  OnlineCalibrationMonitor(const CellCalibration& start, OnlineMonitorOptions options);
  ~OnlineCalibrationMonitor();
  OnlineCalibrationMonitor(const OnlineCalibrationMonitor&) = delete;
  OnlineCalibrationMonitor& operator=(const OnlineCalibrationMonitor&) = delete;

  OnlineUpdate update(const StationaryMeasurement& m);
  [[nodiscard]] bool alarmed() const;
  /// The current online estimate (valid after 3 non-collinear poses; else the start).
  [[nodiscard]] CellCalibration current() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::daemon
