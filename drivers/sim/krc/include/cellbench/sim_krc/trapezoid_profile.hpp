#pragma once

namespace cellbench::sim_krc {

/// A trapezoidal (or, for short moves, triangular) velocity profile over a distance: accelerate at
/// a_max, cruise at v_max, decelerate at a_max. Units are whatever the caller uses (mm, deg).
class TrapezoidProfile {
 public:
  TrapezoidProfile() = default;
  TrapezoidProfile(double distance, double v_max, double a_max);

  double duration() const { return t_total_; }
  double distance() const { return distance_; }
  double peak_velocity() const { return v_peak_; }
  /// Position along the profile at time t (clamped to [0, duration]).
  double position(double t) const;
  double velocity(double t) const;

 private:
  double distance_ = 0.0;
  double a_ = 1.0;
  double v_peak_ = 0.0;
  double t_acc_ = 0.0;
  double t_total_ = 0.0;
};

}  // namespace cellbench::sim_krc
