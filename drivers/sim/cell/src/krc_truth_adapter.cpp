#include "cellbench/sim_cell/krc_truth_adapter.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <utility>

#include "cellbench/calib/kuka_abc.hpp"

namespace cellbench::sim_cell {
namespace {

// Times this far behind the KRC clock (simulated s) are "recent": their absence means the motion
// thread has not caught up yet, so they are worth waiting for.
constexpr double kRecentWindowSimS = 1.0;

}  // namespace

KrcTruthAdapter::KrcTruthAdapter(std::shared_ptr<const sim_krc::TruthSource> krc,
                                 double max_wait_real_s)
    : krc_(std::move(krc)), max_wait_real_s_(max_wait_real_s) {
  if (!krc_) throw std::invalid_argument("KrcTruthAdapter: no KRC truth source");
  if (!(max_wait_real_s_ >= 0.0)) throw std::invalid_argument("KrcTruthAdapter: negative wait");
}

sim_tracker::TrackerSimServer::TimeSource KrcTruthAdapter::clock() const {
  return [krc = krc_] { return krc->now_s(); };
}

std::optional<sim_tracker::Pose> KrcTruthAdapter::observe(double t_s) const {
  std::optional<sim_krc::TruthSample> s = krc_->truth_at(t_s);
  if (!s && t_s > krc_->now_s() - kRecentWindowSimS) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(max_wait_real_s_));
    while (!s && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));  // motion thread: 1 ms steps
      s = krc_->truth_at(t_s);
    }
  }
  if (!s) return std::nullopt;
  const sim_tracker::Pose p = to_tracker_pose(s->T_robot_tcp);
  const std::lock_guard lock(mutex_);
  last_ = p;
  return p;
}

sim_tracker::Pose KrcTruthAdapter::T_robot_tcp(double t_s) const {
  if (auto p = observe(t_s)) return *p;
  const std::lock_guard lock(mutex_);
  return last_;
}

sim_tracker::Pose KrcTruthAdapter::to_tracker_pose(const kuka::KukaPose& k) {
  const Eigen::Isometry3d T =
      calib::pose_from_kuka_xyzabc(k.x_mm, k.y_mm, k.z_mm, k.a_deg, k.b_deg, k.c_deg);
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  sim_tracker::Pose p;
  p.q = {q.w(), q.x(), q.y(), q.z()};
  p.p_mm = {T.translation().x(), T.translation().y(), T.translation().z()};
  return p;
}

}  // namespace cellbench::sim_cell
