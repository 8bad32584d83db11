#pragma once
// Internal to cellbench::calib: the one-pass accumulation of weighted point-pair sums that the
// batch registration runs over every pair. Exposed in this private header so tests can check the
// vector kernel against the scalar one.

#include <array>
#include <cstddef>

namespace cellbench::calib::detail {

/// Raw weighted sums about a reference point (x0 for the source, y0 for the target).
struct RawSums {
  double w = 0.0;
  std::array<double, 3> sx{};
  std::array<double, 3> sy{};
  std::array<double, 9> pxy{};  // row-major: pxy[3a+b] = sum w x_a y_b
  std::array<double, 6> pxx{};  // xx, xy, xz, yy, yz, zz
  double qy = 0.0;
  double min_w = 1.0;  // smallest weight seen (1 when unweighted)

  void add(const RawSums& o);
  [[nodiscard]] bool finite() const;
};

/// Which accumulation kernel ran.
enum class Kernel { kScalar, kAvx2 };

/// Sums over n pairs stored as 3xN column-major arrays (x, y) with optional weights (w may be
/// null). Uses the AVX2+FMA kernel when the CPU has it, else the portable scalar one.
RawSums accumulate(const double* x, const double* y, const double* w, std::ptrdiff_t n,
                   const std::array<double, 3>& x0, const std::array<double, 3>& y0);

/// A specific kernel (for tests and benchmarks). kAvx2 must only be asked for when
/// avx2_available() is true.
RawSums accumulate_with(Kernel kernel, const double* x, const double* y, const double* w,
                        std::ptrdiff_t n, const std::array<double, 3>& x0,
                        const std::array<double, 3>& y0);

[[nodiscard]] bool avx2_available();

}  // namespace cellbench::calib::detail
