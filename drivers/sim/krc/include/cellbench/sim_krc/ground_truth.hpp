#pragma once

#include <cstdint>

#include "cellbench/kuka/kuka_pose.hpp"
#include "cellbench/sim_krc/kr16_kinematics.hpp"

namespace cellbench::sim_krc {

/// Magnitudes of the simulated robot's imperfections (reference/kinematics.md error model,
/// iso9283.md: RP 0.02-0.2 mm, AP 0.2-2 mm uncalibrated). All random draws use `seed`.
struct ImperfectionConfig {
  std::uint64_t seed = 1;
  bool enabled = true;
  double joint_offset_sigma_deg = 0.03;    ///< zero offsets between controller model and truth
  double link_length_sigma_mm = 0.3;       ///< a/d errors of the true arm
  double repeatability_sigma_deg = 0.002;  ///< fresh random joint error per move
  double backlash_deg = 0.004;             ///< direction-dependent, unsensed (gives vAP)
  double servo_natural_hz = 10.0;          ///< second-order servo: settling and overshoot
  double servo_damping = 0.55;
  double path_lag_s = 0.002;      ///< velocity-proportional following error
  double velocity_ripple = 0.01;  ///< relative ripple of the path speed
  double ripple_hz = 6.0;
};

/// The simulator's hidden truth, for tests and for the simulated tracker.
struct GroundTruth {
  ImperfectionConfig config;
  Kr16Parameters nominal;               ///< what the controller believes (RIst, IK)
  Kr16Parameters truth;                 ///< what the arm is (true TCP pose)
  kuka::JointsDeg joint_offsets_deg{};  ///< truth axis = reported axis + offset

  static GroundTruth generate(const ImperfectionConfig& config, const Kr16Parameters& nominal);
};

}  // namespace cellbench::sim_krc
