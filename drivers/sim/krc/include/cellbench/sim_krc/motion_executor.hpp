#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cellbench/kuka/kuka_pose.hpp"
#include "cellbench/sim_krc/ground_truth.hpp"
#include "cellbench/sim_krc/kr16_kinematics.hpp"
#include "cellbench/sim_krc/trapezoid_profile.hpp"
#include "cellbench/sim_krc/truth_source.hpp"

namespace cellbench::sim_krc {

/// A motion as the KRL program receives it over EKI (see docs/kuka.md).
struct SimMove {
  std::uint32_t id = 0;
  bool linear = false;        ///< LIN (true) or PTP (false)
  kuka::KukaPose target;      ///< TCP in BASE[base]
  double velocity = 0.0;      ///< PTP: % of axis speed; LIN: mm/s
  double acceleration = 0.0;  ///< PTP: % of axis acceleration; LIN: mm/s^2
  double blend_mm = 0.0;      ///< C_DIS approximation distance; 0 = exact stop
  int tool = 0;
  int base = 0;
};

/// Something the executor reports to the EKI side.
struct MotionEvent {
  enum Kind { kStarted, kReached, kError };
  std::uint32_t id = 0;
  Kind kind = kStarted;
  std::string text;
};

/// One instant of the simulated arm.
struct MotionSnapshot {
  double t_sim_s = 0.0;
  kuka::JointsDeg q_cmd_deg{};   ///< interpolator setpoint (ASPos)
  kuka::JointsDeg q_act_deg{};   ///< servo actual (AIPos)
  kuka::KukaPose r_sol;          ///< nominal FK of the setpoint, active tool/base 0
  kuka::KukaPose r_ist;          ///< nominal FK of the actual
  kuka::JointsDeg q_true_deg{};  ///< what the true arm's axes are
  kuka::KukaPose true_flange;
  kuka::KukaPose true_tcp;
  bool moving = false;
  std::size_t queued = 0;
};

/// Interpolates EKI motions (trapezoidal profiles, PTP synchronised in joint space, LIN straight
/// in Cartesian space with IK per step, C_DIS blending by superposition), drives a second-order
/// servo model, and applies the seeded imperfections. Not thread-safe: SimKrc serialises access.
class MotionExecutor {
 public:
  MotionExecutor(const GroundTruth& truth, const kuka::JointsDeg& start_deg);
  ~MotionExecutor();
  MotionExecutor(const MotionExecutor&) = delete;
  MotionExecutor& operator=(const MotionExecutor&) = delete;

  /// Checks and queues a move; returns the refusal text if the target is unreachable.
  std::optional<std::string> enqueue(const SimMove& move, std::vector<MotionEvent>& events);
  /// Stops at once (setpoint frozen, servo settles), failing every queued or running move.
  void stop(std::vector<MotionEvent>& events);
  /// Advances by dt seconds of simulated time.
  void step(double dt_s, std::vector<MotionEvent>& events);
  /// Adds RSI axis corrections (deg) to the true and actual axes.
  void set_axis_correction(const std::array<double, 6>& corr) { axis_corr_ = corr; }
  MotionSnapshot snapshot() const;
  /// Only the ground truth of snapshot() (true flange and TCP): one forward kinematics instead of
  /// three, for the per-step truth history.
  TruthSample truth() const;
  void set_tool(int index, const kuka::KukaPose& T_flange_tool);
  void set_base(int index, const kuka::KukaPose& T_robot_base);

  static constexpr int kFrames = 17;  // TOOL_DATA/BASE_DATA[1..16], index 0 = identity
  static constexpr std::array<double, 6> kAxisSpeedDegS = {156, 156, 156, 330, 330, 615};
  static constexpr std::array<double, 6> kAxisAccDegS2 = {300, 300, 300, 600, 600, 1000};

 private:
  struct Segment;
  void begin(Segment& s);
  kuka::JointsDeg eval(Segment& s, bool& failed);
  double remaining_mm(const Segment& s, const kuka::JointsDeg& q) const;
  kuka::KukaPose flange_target(const SimMove& m) const;
  kuka::JointsDeg true_axes_deg() const;

  GroundTruth truth_;
  Kr16Kinematics nominal_;
  Kr16Kinematics true_arm_;
  std::mt19937_64 rng_;
  std::array<kuka::KukaPose, kFrames> tools_{};
  std::array<kuka::KukaPose, kFrames> bases_{};
  std::deque<std::unique_ptr<Segment>> queue_;
  std::unique_ptr<Segment> current_;
  std::unique_ptr<Segment> blending_;  // the next segment while it overlaps current_
  kuka::JointsDeg plan_end_{};         // joints at the end of the last queued move
  kuka::JointsDeg q_cmd_{}, q_cmd_prev_{}, q_act_{}, v_act_{};
  kuka::JointsDeg rep_noise_{}, backlash_{}, axis_corr_{};
  int active_tool_ = 0;
  double t_ = 0.0;
};

}  // namespace cellbench::sim_krc
