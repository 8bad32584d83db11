#include "cellbench/sim_krc/trapezoid_profile.hpp"

#include <cmath>
#include <stdexcept>

namespace cellbench::sim_krc {

TrapezoidProfile::TrapezoidProfile(double distance, double v_max, double a_max)
    : distance_(std::abs(distance)), a_(a_max) {
  if (!(v_max > 0.0) || !(a_max > 0.0)) {
    throw std::invalid_argument("trapezoid profile needs positive velocity and acceleration");
  }
  if (distance_ == 0.0) return;
  // Triangular if the cruise velocity cannot be reached.
  const double d_acc = v_max * v_max / a_max;  // accelerate + decelerate
  if (d_acc >= distance_) {
    v_peak_ = std::sqrt(distance_ * a_max);
    t_acc_ = v_peak_ / a_max;
    t_total_ = 2.0 * t_acc_;
  } else {
    v_peak_ = v_max;
    t_acc_ = v_max / a_max;
    t_total_ = 2.0 * t_acc_ + (distance_ - d_acc) / v_max;
  }
}

double TrapezoidProfile::position(double t) const {
  if (t <= 0.0) return 0.0;
  if (t >= t_total_) return distance_;
  if (t < t_acc_) return 0.5 * a_ * t * t;
  const double t_dec = t_total_ - t_acc_;
  if (t <= t_dec) return 0.5 * a_ * t_acc_ * t_acc_ + v_peak_ * (t - t_acc_);
  const double r = t_total_ - t;
  return distance_ - 0.5 * a_ * r * r;
}

double TrapezoidProfile::velocity(double t) const {
  if (t <= 0.0 || t >= t_total_) return 0.0;
  if (t < t_acc_) return a_ * t;
  if (t <= t_total_ - t_acc_) return v_peak_;
  return a_ * (t_total_ - t);
}

}  // namespace cellbench::sim_krc
