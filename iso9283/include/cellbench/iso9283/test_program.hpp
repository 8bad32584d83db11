#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace cellbench::iso9283 {

enum class MotionType { kPtp, kLin, kCirc };

/// A commanded velocity: a percentage of the rated value, optionally also as an absolute path
/// velocity (mm/s) when the rated velocity is known.
struct Velocity {
  double percent_of_rated = 100.0;
  std::optional<double> mm_s;
};

/// A superimposed weave (for the weaving test, 11.1).
struct Weave {
  double amplitude_mm = 0.0;
  double frequency_hz = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();
};

/// One motion of a test program: move to `target_mm` (MP position, base frame) with orientation
/// `abc_deg` (KUKA A, B, C), then dwell. Data only: the daemon turns it into robot commands.
struct MotionSegment {
  MotionType type = MotionType::kPtp;
  std::string label;  ///< pose name ("P1", "P1+3", "E2", ...) or a description
  Eigen::Vector3d target_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d abc_deg = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> via_mm;  ///< kCirc: auxiliary point
  Velocity velocity;
  double acceleration_percent = 100.0;
  double dwell_s = 0.0;
  double blend_mm = 0.0;  ///< approximate positioning radius; 0 = exact stop
  /// Unit direction of motion into the target (approach direction, for vAP); zero if not fixed.
  Eigen::Vector3d approach_direction = Eigen::Vector3d::Zero();
  std::string direction_id;  ///< approach direction id written to the pose data ("+X", ...)
  bool measure = false;      ///< record an attained pose at the end of the dwell
  bool record_path = false;  ///< record time-stamped samples during the motion
  std::optional<Weave> weave;
};

/// Load at the mechanical interface during a test, recorded as metadata (6.6).
struct LoadCondition {
  double percent_of_rated = 100.0;
  double mass_kg = 0.0;
  Eigen::Vector3d cog_mm = Eigen::Vector3d::Zero();  ///< flange frame
  std::string label = "100 % rated load";
};

/// Warm-up before measuring (6.2): a number of unmeasured cycles, or a duration, or both.
struct WarmUp {
  std::size_t cycles = 0;
  double duration_s = 0.0;
};

/// A complete test program as data: optional setup motions, a cycle repeated `cycles` times (or
/// for `duration_s` seconds, for drift), after a warm-up.
struct TestProgram {
  std::string name;            ///< e.g. "pose accuracy and repeatability"
  std::string characteristic;  ///< e.g. "AP/RP"
  std::string clause;          ///< ISO 9283 clause, e.g. "7.2"
  std::vector<MotionSegment> setup;
  std::vector<MotionSegment> cycle;
  std::size_t cycles = 1;
  double duration_s = 0.0;  ///< > 0: cycle until this much time has passed (drift)
  WarmUp warm_up;
  LoadCondition load;
  Eigen::Vector3d p_flange_mp_mm = Eigen::Vector3d::Zero();  ///< measuring-point offset
  std::string notes;                                         ///< choices made, e.g. the cycle order
};

}  // namespace cellbench::iso9283
