#pragma once

#include <chrono>
#include <stdexcept>

namespace cellbench::sim_krc {

/// Simulated time: runs `time_scale` times faster than the host's steady clock, starting at 0 s
/// when constructed. Device timestamps (IPOC, tracker frames) are in simulated time.
class SimClock {
 public:
  using Steady = std::chrono::steady_clock;

  explicit SimClock(double time_scale = 1.0) : scale_(time_scale), t0_(Steady::now()) {
    if (!(time_scale > 0.0)) throw std::invalid_argument("time scale must be > 0");
  }

  double time_scale() const { return scale_; }
  double now_s() const { return to_sim_s(Steady::now()); }
  double to_sim_s(Steady::time_point t) const {
    return std::chrono::duration<double>(t - t0_).count() * scale_;
  }
  Steady::time_point to_steady(double sim_s) const {
    return t0_ + std::chrono::duration_cast<Steady::duration>(
                     std::chrono::duration<double>(sim_s / scale_));
  }

 private:
  double scale_;
  Steady::time_point t0_;
};

}  // namespace cellbench::sim_krc
