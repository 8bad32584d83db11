#pragma once

#include <array>

namespace cellbench::kuka {

/// A KUKA frame: X, Y, Z [mm] and A, B, C [deg] with R = Rz(A) Ry(B) Rx(C) (intrinsic Z-Y'-X'').
struct KukaPose {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double z_mm = 0.0;
  double a_deg = 0.0;
  double b_deg = 0.0;
  double c_deg = 0.0;

  std::array<double, 6> as_array() const { return {x_mm, y_mm, z_mm, a_deg, b_deg, c_deg}; }
  static KukaPose from_array(const std::array<double, 6>& v) {
    return {v[0], v[1], v[2], v[3], v[4], v[5]};
  }
};

/// Joint angles A1..A6 [deg].
using JointsDeg = std::array<double, 6>;

}  // namespace cellbench::kuka
