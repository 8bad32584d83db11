#pragma once

#include <array>

namespace cellbench::kuka {

/// Limits for RSI corrections, per axis (A1..A6 or X Y Z A B C; mm or deg).
struct CorrectionLimits {
  double max_step_per_cycle = 0.1;  ///< largest change from one cycle to the next
  double max_total = 5.0;           ///< largest absolute correction (RSI AXISCORR/POSCORR default)
};

/// Turns a requested absolute correction into the one sent this cycle: moves toward the request
/// by at most max_step_per_cycle and never beyond +-max_total. Starts (and resets) at zero.
class CorrectionLimiter {
 public:
  explicit CorrectionLimiter(const CorrectionLimits& limits);

  /// One cycle: returns the correction to send. `clamped` is set when a limit was hit.
  const std::array<double, 6>& step(const std::array<double, 6>& requested,
                                    bool* clamped = nullptr) noexcept;
  void reset() noexcept { current_ = {}; }
  const std::array<double, 6>& current() const { return current_; }

 private:
  CorrectionLimits limits_;
  std::array<double, 6> current_{};
};

}  // namespace cellbench::kuka
