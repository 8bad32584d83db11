#pragma once

#include <cstddef>
#include <limits>
#include <string>

namespace cellbench::report {

/// What the measuring uncertainty of a run's characteristics is built from (docs/report.md).
struct UncertaintyInputs {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  /// sigma of one tracker position per axis [mm], estimated from the run's tracker frames.
  double frame_noise_mm = kUnknown;
  /// Tracker frames averaged into one attained pose (>= 1).
  double frames_per_pose = 1.0;
  /// Predicted 1-sigma 3-D registration error at the cube centre (the calibration's tre_mm).
  double registration_tre_mm = kUnknown;
  /// Largest 1-sigma rotation standard deviation of the calibration [deg].
  double rotation_std_deg = kUnknown;
  /// Declared maximum permissible error of the instrument [mm] (0 = none declared).
  double instrument_mpe_mm = 0.0;
  /// Time between tracker frames in program seconds.
  double frame_period_s = kUnknown;
};

/// Standard uncertainties (k = 1) of ISO 9283 characteristics from UncertaintyInputs, each
/// combined in quadrature from three components per axis: the random instrument noise (reduced by
/// averaging), the registration (calibration) error, and the declared instrument MPE as a
/// rectangular distribution (MPE / sqrt 3). Absolute characteristics (AP, AT, CR) take all three;
/// relative ones (RP, RT, RD, AD, vAP, drift) only what does not cancel in a difference or a
/// scatter about a barycentre. NaN where an input is unknown.
class MeasurementUncertainty {
 public:
  explicit MeasurementUncertainty(const UncertaintyInputs& in);

  [[nodiscard]] const UncertaintyInputs& inputs() const { return in_; }
  /// Per axis: one attained pose (noise / sqrt(frames per pose)).
  [[nodiscard]] double pose_point_mm() const;
  /// Per axis: one path point (a crossing interpolated between two frames: frame noise).
  [[nodiscard]] double path_point_mm() const;
  /// Per axis: registration (tre / sqrt 3; 0 when no tre is known, e.g. a manual calibration).
  [[nodiscard]] double registration_mm() const;
  /// Per axis: the declared MPE as rectangular (MPE / sqrt 3).
  [[nodiscard]] double instrument_mm() const;

  /// AP_p, AP_x.., AT_p, CR: a barycentre of n points against a command position.
  [[nodiscard]] double absolute_mm(double point_mm, std::size_t n) const;
  /// RP_l, RT_p: the RP (l + 3 S_l) that the noise of the points alone produces, 3.615 u.
  [[nodiscard]] static double repeatability_mm(double point_mm);
  /// AD_p, vAP_p, dAP_p: the distance of two barycentres of n points each.
  [[nodiscard]] double distance_mm(double point_mm, std::size_t n) const;
  /// RD_p: 3 S of distances between two points: 3 sqrt 2 u.
  [[nodiscard]] static double distance_repeatability_mm(double point_mm);
  /// A path speed from two frames: sqrt 2 * frame noise / frame period.
  [[nodiscard]] double speed_mm_s() const;
  /// Orientation characteristics: the calibration's rotation standard deviation [deg].
  [[nodiscard]] double orientation_deg() const;

  /// Coverage factor of the expanded uncertainty U = k u stated in the report.
  static constexpr double kCoverage = 2.0;
  /// ISO 9283 asks for a measuring uncertainty below this fraction of the value measured.
  static constexpr double kIsoFraction = 0.25;

 private:
  UncertaintyInputs in_;
};

}  // namespace cellbench::report
