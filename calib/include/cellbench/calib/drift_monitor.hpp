#pragma once

#include <cstddef>

namespace cellbench::calib {

struct DriftMonitorOptions {
  /// One-sided CUSUM on chi-square(3) innovations: S <- max(0, S + d2 - 3 - slack). Alarm when
  /// S > threshold. The defaults keep the false-alarm rate low (a single outlier with d2 = 40 does
  /// not alarm) while a shift of ~2 sigma alarms within a few samples.
  double slack = 3.0;
  double threshold = 40.0;
  /// Also alarm on `run_length` consecutive d2 above the chi-square(3) 99 % point (11.34).
  double exceed_d2 = 11.34;
  std::size_t run_length = 5;
};

/// Drift decision over a stream of innovation d^2 values (OnlineRegistration::innovation): flags
/// when the tracker or the robot base has moved relative to the current fit.
class DriftMonitor {
 public:
  explicit DriftMonitor(DriftMonitorOptions options = {}) : options_(options) {}

  /// Feeds one d^2; returns true while in alarm (sticky until reset()).
  bool update(double d2);
  [[nodiscard]] bool alarm() const { return alarm_; }
  [[nodiscard]] double cusum() const { return cusum_; }
  [[nodiscard]] std::size_t samples() const { return samples_; }
  /// Samples seen when the alarm was first raised (0 if none).
  [[nodiscard]] std::size_t alarm_at() const { return alarm_at_; }
  void reset();

 private:
  DriftMonitorOptions options_;
  double cusum_ = 0.0;
  std::size_t run_ = 0;
  std::size_t samples_ = 0;
  std::size_t alarm_at_ = 0;
  bool alarm_ = false;
};

}  // namespace cellbench::calib
