#include "registration_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define CELLBENCH_HAVE_AVX2_KERNEL 1
#endif

namespace cellbench::calib::detail {

void RawSums::add(const RawSums& o) {
  w += o.w;
  for (std::size_t k = 0; k < 3; ++k) {
    sx[k] += o.sx[k];
    sy[k] += o.sy[k];
  }
  for (std::size_t k = 0; k < 9; ++k) pxy[k] += o.pxy[k];
  for (std::size_t k = 0; k < 6; ++k) pxx[k] += o.pxx[k];
  qy += o.qy;
  min_w = std::min(min_w, o.min_w);
}

bool RawSums::finite() const {
  bool ok = std::isfinite(w) && std::isfinite(qy);
  for (double v : sx) ok = ok && std::isfinite(v);
  for (double v : sy) ok = ok && std::isfinite(v);
  for (double v : pxy) ok = ok && std::isfinite(v);
  for (double v : pxx) ok = ok && std::isfinite(v);
  return ok;
}

namespace {

// Blocked summation: each block of kBlock pairs is summed on its own and then added to the total,
// which keeps rounding error growth near sqrt(N / kBlock) * kBlock instead of N for 10^6 pairs.
constexpr std::ptrdiff_t kBlock = 256;
constexpr double kNoWeightYet = std::numeric_limits<double>::infinity();

// Adds pairs [begin, end) to b, one at a time.
template <bool kWeighted>
void add_scalar(RawSums& b, const double* x, const double* y, const double* w, std::ptrdiff_t begin,
                std::ptrdiff_t end, const std::array<double, 3>& x0,
                const std::array<double, 3>& y0) {
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    const double ax = x[3 * i] - x0[0];
    const double ay = x[3 * i + 1] - x0[1];
    const double az = x[3 * i + 2] - x0[2];
    const double bx = y[3 * i] - y0[0];
    const double by = y[3 * i + 1] - y0[1];
    const double bz = y[3 * i + 2] - y0[2];
    double wi = 1.0;
    if constexpr (kWeighted) {
      wi = w[i];
      b.min_w = std::min(b.min_w, wi);
    }
    const double wax = wi * ax;
    const double way = wi * ay;
    const double waz = wi * az;
    b.w += wi;
    b.sx[0] += wax;
    b.sx[1] += way;
    b.sx[2] += waz;
    b.sy[0] += wi * bx;
    b.sy[1] += wi * by;
    b.sy[2] += wi * bz;
    b.pxy[0] += wax * bx;
    b.pxy[1] += wax * by;
    b.pxy[2] += wax * bz;
    b.pxy[3] += way * bx;
    b.pxy[4] += way * by;
    b.pxy[5] += way * bz;
    b.pxy[6] += waz * bx;
    b.pxy[7] += waz * by;
    b.pxy[8] += waz * bz;
    b.pxx[0] += wax * ax;
    b.pxx[1] += wax * ay;
    b.pxx[2] += wax * az;
    b.pxx[3] += way * ay;
    b.pxx[4] += way * az;
    b.pxx[5] += waz * az;
    b.qy += wi * (bx * bx + by * by + bz * bz);
  }
}

template <bool kWeighted>
RawSums accumulate_scalar(const double* x, const double* y, const double* w, std::ptrdiff_t n,
                          const std::array<double, 3>& x0, const std::array<double, 3>& y0) {
  RawSums total;
  total.min_w = kWeighted ? kNoWeightYet : 1.0;
  for (std::ptrdiff_t begin = 0; begin < n; begin += kBlock) {
    RawSums b;
    b.min_w = total.min_w;
    add_scalar<kWeighted>(b, x, y, w, begin, std::min(n, begin + kBlock), x0, y0);
    total.add(b);
  }
  return total;
}

#ifdef CELLBENCH_HAVE_AVX2_KERNEL
// The vector kernel is hand-written with intrinsics because the compiler cannot vectorise these
// 22 running sums over interleaved xyz points without reassociating them (-ffast-math), and the
// registration must be several times faster than Eigen::umeyama at 10^4 pairs. It reads 4 pairs
// per step, de-interleaves them into x/y/z lanes in registers, and keeps 4 independent partial
// sums per quantity (lane order is fixed, so results are deterministic).

// Three loads of 4 interleaved points [x0 y0 z0 x1][y1 z1 x2 y2][z2 x3 y3 z3] -> X, Y, Z lanes.
__attribute__((target("avx2,fma"), always_inline)) inline void deinterleave(const double* p,
                                                                            __m256d& X, __m256d& Y,
                                                                            __m256d& Z) {
  const __m256d a = _mm256_loadu_pd(p);
  const __m256d b = _mm256_loadu_pd(p + 4);
  const __m256d c = _mm256_loadu_pd(p + 8);
  const __m256d m1 = _mm256_permute2f128_pd(a, c, 0x21);  // z0 x1 z2 x3
  const __m256d m2 = _mm256_permute2f128_pd(a, c, 0x30);  // x0 y0 y3 z3
  X = _mm256_blend_pd(_mm256_blend_pd(m2, m1, 0b1010), b, 0b0100);
  Y = _mm256_permute_pd(_mm256_blend_pd(m2, b, 0b1001), 0b0101);
  Z = _mm256_blend_pd(_mm256_blend_pd(m1, b, 0b0010), m2, 0b1000);
}

__attribute__((target("avx2,fma"), always_inline)) inline double hsum(__m256d v) {
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, v);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

template <bool kWeighted>
__attribute__((target("avx2,fma"))) RawSums accumulate_avx2(const double* x, const double* y,
                                                            const double* w, std::ptrdiff_t n,
                                                            const std::array<double, 3>& x0,
                                                            const std::array<double, 3>& y0) {
  const __m256d x0x = _mm256_set1_pd(x0[0]);
  const __m256d x0y = _mm256_set1_pd(x0[1]);
  const __m256d x0z = _mm256_set1_pd(x0[2]);
  const __m256d y0x = _mm256_set1_pd(y0[0]);
  const __m256d y0y = _mm256_set1_pd(y0[1]);
  const __m256d y0z = _mm256_set1_pd(y0[2]);
  RawSums total;
  total.min_w = kWeighted ? kNoWeightYet : 1.0;
  for (std::ptrdiff_t begin = 0; begin < n; begin += kBlock) {
    const std::ptrdiff_t end = std::min(n, begin + kBlock);
    const std::ptrdiff_t vec_end = begin + (end - begin) / 4 * 4;
    __m256d sw = _mm256_setzero_pd();
    __m256d minw = _mm256_set1_pd(1.0);
    if constexpr (kWeighted) minw = _mm256_set1_pd(w[begin]);
    __m256d sx[3] = {sw, sw, sw};
    __m256d sy[3] = {sw, sw, sw};
    __m256d pxy[9] = {sw, sw, sw, sw, sw, sw, sw, sw, sw};
    __m256d pxx[6] = {sw, sw, sw, sw, sw, sw};
    __m256d qy = sw;
    for (std::ptrdiff_t i = begin; i < vec_end; i += 4) {
      __m256d ax, ay, az, bx, by, bz;
      deinterleave(x + 3 * i, ax, ay, az);
      deinterleave(y + 3 * i, bx, by, bz);
      ax = _mm256_sub_pd(ax, x0x);
      ay = _mm256_sub_pd(ay, x0y);
      az = _mm256_sub_pd(az, x0z);
      bx = _mm256_sub_pd(bx, y0x);
      by = _mm256_sub_pd(by, y0y);
      bz = _mm256_sub_pd(bz, y0z);
      __m256d wax = ax;
      __m256d way = ay;
      __m256d waz = az;
      __m256d wbx = bx;
      if constexpr (kWeighted) {
        const __m256d wi = _mm256_loadu_pd(w + i);
        minw = _mm256_min_pd(minw, wi);
        sw = _mm256_add_pd(sw, wi);
        wax = _mm256_mul_pd(wi, ax);
        way = _mm256_mul_pd(wi, ay);
        waz = _mm256_mul_pd(wi, az);
        wbx = _mm256_mul_pd(wi, bx);
        sy[1] = _mm256_fmadd_pd(wi, by, sy[1]);
        sy[2] = _mm256_fmadd_pd(wi, bz, sy[2]);
        qy = _mm256_fmadd_pd(wbx, bx, qy);
        qy = _mm256_fmadd_pd(_mm256_mul_pd(wi, by), by, qy);
        qy = _mm256_fmadd_pd(_mm256_mul_pd(wi, bz), bz, qy);
      } else {
        sy[1] = _mm256_add_pd(sy[1], by);
        sy[2] = _mm256_add_pd(sy[2], bz);
        qy = _mm256_fmadd_pd(bx, bx, qy);
        qy = _mm256_fmadd_pd(by, by, qy);
        qy = _mm256_fmadd_pd(bz, bz, qy);
      }
      sx[0] = _mm256_add_pd(sx[0], wax);
      sx[1] = _mm256_add_pd(sx[1], way);
      sx[2] = _mm256_add_pd(sx[2], waz);
      sy[0] = _mm256_add_pd(sy[0], wbx);
      pxy[0] = _mm256_fmadd_pd(wax, bx, pxy[0]);
      pxy[1] = _mm256_fmadd_pd(wax, by, pxy[1]);
      pxy[2] = _mm256_fmadd_pd(wax, bz, pxy[2]);
      pxy[3] = _mm256_fmadd_pd(way, bx, pxy[3]);
      pxy[4] = _mm256_fmadd_pd(way, by, pxy[4]);
      pxy[5] = _mm256_fmadd_pd(way, bz, pxy[5]);
      pxy[6] = _mm256_fmadd_pd(waz, bx, pxy[6]);
      pxy[7] = _mm256_fmadd_pd(waz, by, pxy[7]);
      pxy[8] = _mm256_fmadd_pd(waz, bz, pxy[8]);
      pxx[0] = _mm256_fmadd_pd(wax, ax, pxx[0]);
      pxx[1] = _mm256_fmadd_pd(wax, ay, pxx[1]);
      pxx[2] = _mm256_fmadd_pd(wax, az, pxx[2]);
      pxx[3] = _mm256_fmadd_pd(way, ay, pxx[3]);
      pxx[4] = _mm256_fmadd_pd(way, az, pxx[4]);
      pxx[5] = _mm256_fmadd_pd(waz, az, pxx[5]);
    }
    RawSums b;
    b.w = kWeighted ? hsum(sw) : static_cast<double>(vec_end - begin);
    for (std::size_t k = 0; k < 3; ++k) {
      b.sx[k] = hsum(sx[k]);
      b.sy[k] = hsum(sy[k]);
    }
    for (std::size_t k = 0; k < 9; ++k) b.pxy[k] = hsum(pxy[k]);
    for (std::size_t k = 0; k < 6; ++k) b.pxx[k] = hsum(pxx[k]);
    b.qy = hsum(qy);
    if constexpr (kWeighted) {
      alignas(32) double lanes[4];
      _mm256_store_pd(lanes, minw);
      b.min_w = std::min(std::min(lanes[0], lanes[1]), std::min(lanes[2], lanes[3]));
    }
    add_scalar<kWeighted>(b, x, y, w, vec_end, end, x0, y0);  // the last 0..3 pairs
    total.add(b);
  }
  return total;
}
#endif

}  // namespace

bool avx2_available() {
#ifdef CELLBENCH_HAVE_AVX2_KERNEL
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
#else
  return false;
#endif
}

RawSums accumulate_with(Kernel kernel, const double* x, const double* y, const double* w,
                        std::ptrdiff_t n, const std::array<double, 3>& x0,
                        const std::array<double, 3>& y0) {
#ifdef CELLBENCH_HAVE_AVX2_KERNEL
  if (kernel == Kernel::kAvx2) {
    return w != nullptr ? accumulate_avx2<true>(x, y, w, n, x0, y0)
                        : accumulate_avx2<false>(x, y, w, n, x0, y0);
  }
#else
  (void)kernel;
#endif
  return w != nullptr ? accumulate_scalar<true>(x, y, w, n, x0, y0)
                      : accumulate_scalar<false>(x, y, w, n, x0, y0);
}

RawSums accumulate(const double* x, const double* y, const double* w, std::ptrdiff_t n,
                   const std::array<double, 3>& x0, const std::array<double, 3>& y0) {
  return accumulate_with(avx2_available() ? Kernel::kAvx2 : Kernel::kScalar, x, y, w, n, x0, y0);
}

}  // namespace cellbench::calib::detail
