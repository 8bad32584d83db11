#pragma once
// Internal helpers: mean and sample standard deviation (n - 1), as ISO 9283 uses throughout.

#include <cmath>
#include <cstddef>
#include <vector>

namespace cellbench::iso9283::detail {

inline double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

/// Sample standard deviation with n - 1; 0 for n < 2 (callers check n where it matters).
inline double sample_sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace cellbench::iso9283::detail
