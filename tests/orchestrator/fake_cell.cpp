#include "fake_cell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <utility>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/kuka/eki_client.hpp"

namespace cellbench::test {
namespace {

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

constexpr std::int64_t kKeepUs = 60'000'000;

}  // namespace

FakeCell::FakeCell(FakeCellTruth truth) : truth_(std::move(truth)), rng_(truth_.seed) {
  thread_ = std::thread([this] {
    std::unique_lock lock(m_);
    while (!stop_thread_) {
      lock.unlock();
      tick();
      lock.lock();
      cv_.wait_for(lock, std::chrono::milliseconds(4), [this] { return stop_thread_; });
    }
  });
}

FakeCell::~FakeCell() {
  {
    std::lock_guard lock(m_);
    stop_thread_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void FakeCell::set_robot_connected(bool up) {
  std::lock_guard lock(m_);
  robot_up_ = up;
}

void FakeCell::set_tracker_connected(bool up) {
  std::lock_guard lock(m_);
  tracker_up_ = up;
}

void FakeCell::set_move_error(const std::string& text) {
  std::lock_guard lock(m_);
  move_error_ = text;
}

void FakeCell::set_on_reached(std::function<void(int n)> f) {
  std::lock_guard lock(m_);
  on_reached_ = std::move(f);
}

void FakeCell::tick() {
  daemon::RobotPort::MoveDone done;
  daemon::MoveOutcome outcome;
  std::function<void(int)> on_reached;
  int reached = 0;
  {
    std::lock_guard lock(m_);
    const std::int64_t t = now_us();
    if (motion_) {
      const double u = std::min(1.0, static_cast<double>(t - motion_->t0_us) /
                                         static_cast<double>(motion_->t1_us - motion_->t0_us));
      for (std::size_t i = 0; i < 6; ++i) {
        pose_[i] = motion_->from[i] + u * (motion_->to[i] - motion_->from[i]);
      }
      if (!robot_up_) {
        done = std::move(motion_->done);
        outcome = {daemon::MoveOutcome::Kind::kLinkLost, "EKI disconnected"};
        motion_.reset();
      } else if (u >= 1.0) {
        done = std::move(motion_->done);
        outcome = {daemon::MoveOutcome::Kind::kReached, ""};
        motion_.reset();
        on_reached = on_reached_;
        reached = ++reached_;
      }
    }
    if (robot_up_) {
      daemon::RobotObservation r;
      r.t_host_us = t;
      r.ipoc = ++ipoc_;
      r.pose_robot = pose_;
      r.pose_cmd_robot = pose_;
      robot_hist_.push_back(r);
      while (!robot_hist_.empty() && robot_hist_.front().t_host_us < t - kKeepUs) {
        robot_hist_.pop_front();
      }
    }
    if (tracker_up_) {
      const Eigen::Matrix3d R = calib::rotation_from_kuka_abc_deg(pose_[3], pose_[4], pose_[5]);
      const Eigen::Vector3d flange =
          Eigen::Vector3d(pose_[0], pose_[1], pose_[2]) + truth_.flange_error_mm;
      const Eigen::Vector3d p_robot = flange + R * truth_.p_flange_marker_mm;
      std::normal_distribution<double> noise(0.0, truth_.tracker_noise_mm);
      Eigen::Vector3d p = truth_.q_tracker_robot * p_robot + truth_.t_tracker_robot_mm;
      for (int i = 0; i < 3; ++i) p(i) += noise(rng_);
      daemon::TrackerObservation o;
      o.t_host_us = t;
      o.t_recv_us = t;
      o.frame = ++frame_;
      o.visible = true;
      o.p_tracker_mm = {p.x(), p.y(), p.z()};
      tracker_hist_.push_back(o);
      while (!tracker_hist_.empty() && tracker_hist_.front().t_host_us < t - kKeepUs) {
        tracker_hist_.pop_front();
      }
    }
  }
  if (on_reached) on_reached(reached);
  if (done) done(outcome);
}

bool FakeCell::Robot::connected() const {
  std::lock_guard lock(c_.m_);
  return c_.robot_up_;
}

std::string FakeCell::Robot::problem() const {
  std::lock_guard lock(c_.m_);
  return c_.robot_up_ ? "" : "EKI disconnected";
}

std::optional<daemon::RobotObservation> FakeCell::Robot::latest() const {
  std::lock_guard lock(c_.m_);
  if (c_.robot_hist_.empty()) return std::nullopt;
  return c_.robot_hist_.back();
}

std::vector<daemon::RobotObservation> FakeCell::Robot::history(std::int64_t from_us,
                                                               std::int64_t to_us) const {
  std::lock_guard lock(c_.m_);
  const auto& h = c_.robot_hist_;
  auto it = std::lower_bound(h.begin(), h.end(), from_us,
                             [](const auto& r, std::int64_t t) { return r.t_host_us < t; });
  std::vector<daemon::RobotObservation> out;
  for (; it != h.end() && it->t_host_us <= to_us; ++it) out.push_back(*it);
  return out;
}

void FakeCell::Robot::move(const kuka::MoveCommand& command, MoveDone done) {
  if (!std::isfinite(command.target.x_mm) || command.velocity <= 0.0) {
    throw kuka::EkiCommandRejected("bad command");
  }
  ++c_.moves_;
  MoveDone finished;
  daemon::MoveOutcome outcome;
  {
    std::lock_guard lock(c_.m_);
    if (!c_.robot_up_) {
      throw kuka::EkiCommandRejected("not connected");
    }
    if (c_.motion_) {
      finished = std::move(c_.motion_->done);
      outcome = {daemon::MoveOutcome::Kind::kStopped, "superseded"};
      c_.motion_.reset();
    }
    if (!c_.move_error_.empty()) {
      Motion m;
      m.done = std::move(done);
      // An error is reported by the tick thread like a real driver would.
      m.from = c_.pose_;
      m.to = c_.pose_;
      m.t0_us = now_us();
      m.t1_us = m.t0_us + 1000;
      c_.motion_ = std::move(m);
      const std::string text = c_.move_error_;
      auto d = std::move(c_.motion_->done);
      c_.motion_->done = [d, text](const daemon::MoveOutcome&) {
        d(daemon::MoveOutcome{daemon::MoveOutcome::Kind::kError, text});
      };
    } else {
      Motion m;
      m.from = c_.pose_;
      m.to = command.target.as_array();
      const double dist = (Eigen::Vector3d(m.to[0], m.to[1], m.to[2]) -
                           Eigen::Vector3d(m.from[0], m.from[1], m.from[2]))
                              .norm();
      const double dur = std::max(c_.truth_.move_min_s, dist / c_.truth_.move_speed_mm_s);
      m.t0_us = now_us();
      m.t1_us = m.t0_us + static_cast<std::int64_t>(dur * 1e6);
      m.done = std::move(done);
      c_.motion_ = std::move(m);
    }
  }
  if (finished) finished(outcome);
}

void FakeCell::Robot::stop() {
  ++c_.stops_;
  std::lock_guard lock(c_.m_);
  if (c_.motion_) {
    // Halt where it is; the tick thread reports kStopped.
    auto d = std::move(c_.motion_->done);
    c_.motion_->to = c_.pose_;
    c_.motion_->from = c_.pose_;
    c_.motion_->t1_us = c_.motion_->t0_us + 1;
    c_.motion_->done = [d](const daemon::MoveOutcome&) {
      d(daemon::MoveOutcome{daemon::MoveOutcome::Kind::kStopped, "stopped"});
    };
  }
}

bool FakeCell::Tracker::connected() const {
  std::lock_guard lock(c_.m_);
  return c_.tracker_up_;
}

std::string FakeCell::Tracker::problem() const {
  std::lock_guard lock(c_.m_);
  return c_.tracker_up_ ? "" : "no frames (link stalled)";
}

std::optional<daemon::TrackerObservation> FakeCell::Tracker::latest(const std::string&) const {
  std::lock_guard lock(c_.m_);
  if (c_.tracker_hist_.empty()) return std::nullopt;
  return c_.tracker_hist_.back();
}

std::vector<daemon::TrackerObservation> FakeCell::Tracker::history(const std::string&,
                                                                   std::int64_t from_us,
                                                                   std::int64_t to_us) const {
  std::lock_guard lock(c_.m_);
  const auto& h = c_.tracker_hist_;
  auto it = std::lower_bound(h.begin(), h.end(), from_us,
                             [](const auto& o, std::int64_t t) { return o.t_host_us < t; });
  std::vector<daemon::TrackerObservation> out;
  for (; it != h.end() && it->t_host_us <= to_us; ++it) out.push_back(*it);
  return out;
}

}  // namespace cellbench::test
