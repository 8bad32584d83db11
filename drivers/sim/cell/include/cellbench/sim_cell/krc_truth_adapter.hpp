#pragma once

#include <memory>
#include <mutex>
#include <optional>

#include "cellbench/kuka/kuka_pose.hpp"
#include "cellbench/sim_krc/truth_source.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"
#include "cellbench/sim_tracker/truth_source.hpp"

namespace cellbench::sim_cell {

/// Lets the simulated tracker observe the simulated KRC: implements the tracker's TruthSource
/// from the KRC's ground-truth history.
///
/// Time base: the tracker's t_s is the KRC's simulated time. Construct the TrackerSimServer with
/// clock() as its time source; its frame numbers (frame = floor(t_s * rate)) and the frame times
/// at which it asks for the truth then run in the KRC's simulated seconds, also when the KRC runs
/// time-scaled (a 60 Hz tracker then gives 60 frames per simulated second).
///
/// Missing truth: the KRC's history lags its clock by up to one motion wake-up (about 1 ms real).
/// A recent time that is not simulated yet is waited for, at most `max_wait_real_s` of host time
/// (on the tracker's I/O thread, like a tracker's processing delay); a time that stays outside
/// the history (older than the kept 60 s, before the KRC started, or a stopped KRC) gives nullopt
/// from observe(), and the tracker reports the robot's tools MISSING for that frame. No stale or
/// invented pose is ever reported as a measurement.
class KrcTruthAdapter final : public sim_tracker::TruthSource {
 public:
  explicit KrcTruthAdapter(std::shared_ptr<const sim_krc::TruthSource> krc,
                           double max_wait_real_s = 0.05);

  /// The KRC's simulated time, for TrackerSimServer's time source.
  [[nodiscard]] sim_tracker::TrackerSimServer::TimeSource clock() const;

  [[nodiscard]] std::optional<sim_tracker::Pose> observe(double t_s) const override;
  /// observe(t_s), or the last pose observed if there is none (identity before any): for
  /// callers without a notion of a missing pose. The simulated tracker uses observe().
  [[nodiscard]] sim_tracker::Pose T_robot_tcp(double t_s) const override;

  /// KUKA XYZABC (R = Rz(A) Ry(B) Rx(C), deg) to the tracker's unit quaternion (w first, w >= 0)
  /// and mm.
  [[nodiscard]] static sim_tracker::Pose to_tracker_pose(const kuka::KukaPose& p);

 private:
  std::shared_ptr<const sim_krc::TruthSource> krc_;
  double max_wait_real_s_;
  mutable std::mutex mutex_;  // guards last_
  mutable sim_tracker::Pose last_;
};

}  // namespace cellbench::sim_cell
