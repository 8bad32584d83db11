#include "cellbench/report/measurement_uncertainty.hpp"

#include <algorithm>
#include <cmath>

namespace cellbench::report {
namespace {

const double kSqrt2 = std::sqrt(2.0);
const double kSqrt3 = std::sqrt(3.0);
/// E[l] + 3 SD(l) of a 3-D isotropic Gaussian of unit sigma: sqrt(8/pi) + 3 * 0.6734.
constexpr double kRpPerSigma = 3.6159;

}  // namespace

MeasurementUncertainty::MeasurementUncertainty(const UncertaintyInputs& in) : in_(in) {}

double MeasurementUncertainty::pose_point_mm() const {
  return in_.frame_noise_mm / std::sqrt(std::max(1.0, in_.frames_per_pose));
}

double MeasurementUncertainty::path_point_mm() const { return in_.frame_noise_mm; }

double MeasurementUncertainty::registration_mm() const {
  return std::isfinite(in_.registration_tre_mm) ? in_.registration_tre_mm / kSqrt3 : 0.0;
}

double MeasurementUncertainty::instrument_mm() const {
  return std::max(0.0, in_.instrument_mpe_mm) / kSqrt3;
}

double MeasurementUncertainty::absolute_mm(double point_mm, std::size_t n) const {
  const double nn = static_cast<double>(std::max<std::size_t>(1, n));
  const double r = registration_mm();
  const double i = instrument_mm();
  return std::sqrt(r * r + i * i + point_mm * point_mm / nn);
}

double MeasurementUncertainty::repeatability_mm(double point_mm) { return kRpPerSigma * point_mm; }

double MeasurementUncertainty::distance_mm(double point_mm, std::size_t n) const {
  const double nn = static_cast<double>(std::max<std::size_t>(1, n));
  const double i = instrument_mm();
  return std::sqrt(2.0 * i * i + 2.0 * point_mm * point_mm / nn);
}

double MeasurementUncertainty::distance_repeatability_mm(double point_mm) {
  return 3.0 * kSqrt2 * point_mm;
}

double MeasurementUncertainty::speed_mm_s() const {
  if (!(in_.frame_period_s > 0.0)) return UncertaintyInputs::kUnknown;
  return kSqrt2 * in_.frame_noise_mm / in_.frame_period_s;
}

double MeasurementUncertainty::orientation_deg() const { return in_.rotation_std_deg; }

}  // namespace cellbench::report
