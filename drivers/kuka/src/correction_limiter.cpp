#include "cellbench/kuka/correction_limiter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cellbench::kuka {

CorrectionLimiter::CorrectionLimiter(const CorrectionLimits& limits) : limits_(limits) {
  if (!(limits_.max_step_per_cycle >= 0.0) || !(limits_.max_total >= 0.0)) {
    throw std::invalid_argument("correction limits must be non-negative numbers");
  }
}

const std::array<double, 6>& CorrectionLimiter::step(const std::array<double, 6>& requested,
                                                     bool* clamped) noexcept {
  bool hit = false;
  for (std::size_t i = 0; i < 6; ++i) {
    double want = std::isfinite(requested[i]) ? requested[i] : current_[i];
    if (want > limits_.max_total || want < -limits_.max_total) {
      want = std::clamp(want, -limits_.max_total, limits_.max_total);
      hit = true;
    }
    const double delta = want - current_[i];
    if (std::abs(delta) > limits_.max_step_per_cycle) {
      current_[i] += delta > 0 ? limits_.max_step_per_cycle : -limits_.max_step_per_cycle;
      hit = true;
    } else {
      current_[i] = want;
    }
  }
  if (clamped != nullptr) *clamped = hit;
  return current_;
}

}  // namespace cellbench::kuka
