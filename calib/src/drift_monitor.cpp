#include "cellbench/calib/drift_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace cellbench::calib {

bool DriftMonitor::update(double d2) {
  if (!std::isfinite(d2)) d2 = options_.threshold + options_.exceed_d2;  // treat as a large jump
  ++samples_;
  cusum_ = std::max(0.0, cusum_ + d2 - 3.0 - options_.slack);
  run_ = d2 > options_.exceed_d2 ? run_ + 1 : 0;
  if (!alarm_ && (cusum_ > options_.threshold || run_ >= options_.run_length)) {
    alarm_ = true;
    alarm_at_ = samples_;
  }
  return alarm_;
}

void DriftMonitor::reset() {
  cusum_ = 0.0;
  run_ = 0;
  samples_ = 0;
  alarm_at_ = 0;
  alarm_ = false;
}

}  // namespace cellbench::calib
