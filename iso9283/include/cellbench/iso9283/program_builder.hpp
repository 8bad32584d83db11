#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/iso9283/test_cube.hpp"
#include "cellbench/iso9283/test_program.hpp"

namespace cellbench::iso9283 {

/// Settings shared by all generated programs; defaults follow ISO 9283 where it is known and are
/// marked [U] where it is not.
struct ProgramOptions {
  int plane = 1;          ///< diagonal plane 1..4
  double fraction = 0.1;  ///< P2..P5 position on the diagonals
  /// Pose cycle order for AP/RP (7.2.1) [R-med: P1 -> P5 -> P4 -> P3 -> P2; some texts use P1..P5].
  std::vector<int> pose_order = {1, 5, 4, 3, 2};
  Eigen::Vector3d abc_deg = Eigen::Vector3d::Zero();  ///< tool orientation held during the tests
  double velocity_percent = 100.0;
  std::optional<double> rated_velocity_mm_s;  ///< to express velocities also in mm/s
  std::optional<double> path_velocity_mm_s;   ///< absolute path velocity (overrides the percentage)
  double dwell_s = 1.0;            ///< dwell at measured poses (read after stabilisation)
  double settle_dwell_s = 3.0;     ///< dwell for stabilisation / overshoot / posing time recordings
  std::size_t pose_cycles = 30;    ///< AP/RP, vAP, AD/RD, exchangeability
  std::size_t dynamic_cycles = 3;  ///< stabilisation, overshoot, corners, posing time, weaving
  std::size_t path_cycles = 10;    ///< AT/RT, reorientation, AV/RV/FV
  double drift_duration_s = 8.0 * 3600.0;
  WarmUp warm_up{3, 0.0};
  LoadCondition load;
  Eigen::Vector3d p_flange_mp_mm = Eigen::Vector3d::Zero();
  /// vAP: poses and approach distance [U: ISO recollection P1, P2, P4; directions along +X, +Y,
  /// +Z].
  std::vector<int> multidirectional_poses = {1, 2, 4};
  double approach_distance_mm = 100.0;
  /// Circles centred at P1 in the test plane [U: large diameter 80 % of the edge, small 10 % of
  /// it].
  double large_circle_diameter_fraction = 0.8;
  double small_circle_diameter_ratio = 0.1;
  double blend_mm = 10.0;           ///< blended-corner approximation radius [U]
  double reorientation_deg = 30.0;  ///< +/- change of A, B, C along the reorientation path [U]
  Weave weave{5.0, 2.0, Eigen::Vector3d::Zero()};  ///< zero direction = in-plane normal to the path
};

/// Builds the ISO 9283 test programs for one cube as data.
class ProgramBuilder {
 public:
  ProgramBuilder(const TestCube& cube, ProgramOptions options = {});

  [[nodiscard]] const CubePoses& poses() const { return poses_; }
  [[nodiscard]] const ProgramOptions& options() const { return options_; }

  [[nodiscard]] TestProgram pose_accuracy_repeatability() const;  ///< 7.2.1/7.2.2
  [[nodiscard]] TestProgram multidirectional() const;             ///< 7.2.3
  [[nodiscard]] TestProgram distance() const;                     ///< 7.3, P2 <-> P4
  [[nodiscard]] TestProgram stabilisation_overshoot() const;      ///< 7.4/7.5
  [[nodiscard]] TestProgram drift() const;                        ///< 7.6
  [[nodiscard]] TestProgram exchangeability() const;        ///< 7.7 (same as AP/RP, per robot)
  [[nodiscard]] TestProgram linear_path() const;            ///< 8.2/8.3, P2 -> P4
  [[nodiscard]] TestProgram circle(bool large) const;       ///< 8.2/8.3
  [[nodiscard]] TestProgram rectangle(bool blended) const;  ///< 8.5, corners E1..E4 = P2..P5
  [[nodiscard]] TestProgram reorientation() const;          ///< 8.4
  [[nodiscard]] TestProgram path_velocity() const;          ///< 8.6
  [[nodiscard]] TestProgram minimum_posing_time() const;    ///< 9
  [[nodiscard]] TestProgram weaving() const;                ///< 11.1
  /// All of the above (both circles, both rectangles).
  [[nodiscard]] std::vector<TestProgram> all() const;

  /// Rectangle corners E1..E4 for the corner test (= P2, P3, P4, P5) [U].
  [[nodiscard]] std::vector<Eigen::Vector3d> rectangle_corners() const;
  /// In-plane unit vectors of the test plane: u along P2 -> P3 side, v = normal x u.
  [[nodiscard]] Eigen::Vector3d plane_u() const;
  [[nodiscard]] Eigen::Vector3d plane_v() const;

 private:
  [[nodiscard]] MotionSegment move(MotionType type, const std::string& label,
                                   const Eigen::Vector3d& target, double dwell, bool measure) const;
  [[nodiscard]] Velocity velocity(double percent) const;
  [[nodiscard]] TestProgram base(const std::string& name, const std::string& ch,
                                 const std::string& clause, std::size_t cycles) const;

  TestCube cube_;
  ProgramOptions options_;
  CubePoses poses_;
};

}  // namespace cellbench::iso9283
