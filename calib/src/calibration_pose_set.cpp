#include "cellbench/calib/calibration_pose_set.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <random>
#include <string>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// Uniform in [0, 1) from the top 53 bits: identical on every standard library.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Fisher-Yates with the generator's raw output (std::shuffle's use of it is unspecified).
std::vector<int> permutation(int n, std::mt19937_64& rng) {
  std::vector<int> p(static_cast<std::size_t>(n));
  std::iota(p.begin(), p.end(), 0);
  for (int i = n - 1; i > 0; --i) {
    const auto j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
    std::swap(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(j)]);
  }
  return p;
}

/// Latin hypercube on [-1, 1]: one value in each of n equal sub-intervals, in random order.
std::vector<double> latin(int n, std::mt19937_64& rng) {
  const std::vector<int> p = permutation(n, rng);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = -1.0 + 2.0 * (p[i] + unit(rng)) / n;
  }
  return v;
}

void invalid(const std::string& what) {
  throw CalibError(CalibErrorKind::kInvalidInput, "calibration_pose_set: " + what);
}

/// Smallest / largest eigenvalue of sum (R_i - R_mean)^T (R_i - R_mean): 0 when some flange
/// direction v has R_i v the same for all poses (the tool offset along v is then undetermined).
double orientation_spread_ratio(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (const auto& T : poses) mean += T.linear();
  mean /= static_cast<double>(poses.size());
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const auto& T : poses) {
    const Eigen::Matrix3d D = T.linear() - mean;
    M += D.transpose() * D;
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues();
  return ev(2) > 0.0 ? ev(0) / ev(2) : 0.0;
}

}  // namespace

std::vector<Eigen::Isometry3d> calibration_pose_set(const Eigen::Vector3d& cube_centre_mm,
                                                    double cube_side_mm,
                                                    const Eigen::Matrix3d& R_nominal,
                                                    const CalibrationPoseSetOptions& options) {
  if (options.count < 6) {
    invalid("count " + std::to_string(options.count) +
            " is below 6 (a base + tool solve needs at least 6 poses)");
  }
  if (!cube_centre_mm.allFinite()) invalid("cube centre is not finite");
  if (!std::isfinite(cube_side_mm) || cube_side_mm <= 0.0) {
    invalid("cube side " + std::to_string(cube_side_mm) + " mm is not positive and finite");
  }
  if (!std::isfinite(options.margin_fraction) || options.margin_fraction < 0.0 ||
      options.margin_fraction >= 0.5) {
    invalid("margin_fraction " + std::to_string(options.margin_fraction) + " is not in [0, 0.5)");
  }
  if (!std::isfinite(options.tilt_deg) || options.tilt_deg <= 0.0 || options.tilt_deg > 90.0) {
    invalid("tilt_deg " + std::to_string(options.tilt_deg) +
            " is not in (0, 90] (tilts are needed for an identifiable tool offset)");
  }
  if (!std::isfinite(options.twist_deg) || options.twist_deg < 0.0 || options.twist_deg > 180.0) {
    invalid("twist_deg " + std::to_string(options.twist_deg) + " is not in [0, 180]");
  }
  if (!R_nominal.allFinite() ||
      (R_nominal.transpose() * R_nominal - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      R_nominal.determinant() < 0.0) {
    invalid("R_nominal is not a rotation matrix");
  }

  const double half_mm = 0.5 * cube_side_mm * (1.0 - 2.0 * options.margin_fraction);
  const int n = options.count;
  std::mt19937_64 rng(options.seed);
  std::vector<Eigen::Isometry3d> poses;
  for (int attempt = 0; attempt < 100; ++attempt) {
    poses.clear();
    const std::vector<double> ax = latin(n, rng);
    const std::vector<double> ay = latin(n, rng);
    const std::vector<double> az = latin(n, rng);
    for (int i = 0; i < n; ++i) {
      const int octant = i % 8;
      Eigen::Vector3d offset;
      for (int k = 0; k < 3; ++k) {
        const double sign = ((octant >> k) & 1) != 0 ? 1.0 : -1.0;
        offset(k) = sign * half_mm * unit(rng);
      }
      const auto s = static_cast<std::size_t>(i);
      const Eigen::Matrix3d R =
          R_nominal *
          (Eigen::AngleAxisd(ax[s] * options.tilt_deg * kDegToRad, Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(ay[s] * options.tilt_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(az[s] * options.twist_deg * kDegToRad, Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = R;
      T.translation() = cube_centre_mm + offset;
      poses.push_back(T);
    }
    if (orientation_spread_ratio(poses) >= 0.01) return poses;
  }
  throw CalibError(CalibErrorKind::kUnidentifiable,
                   "calibration_pose_set: no draw of " + std::to_string(n) +
                       " orientations moves every flange axis (increase tilt_deg or count)");
}

}  // namespace cellbench::calib
