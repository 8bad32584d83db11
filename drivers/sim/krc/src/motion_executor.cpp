#include "cellbench/sim_krc/motion_executor.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "pose_math.hpp"

namespace cellbench::sim_krc {

using detail::to_iso;
using detail::to_pose;

struct MotionExecutor::Segment {
  SimMove move;
  kuka::JointsDeg q_start{};
  kuka::JointsDeg q_end{};
  kuka::JointsDeg q_last{};  // IK seed along a LIN path
  Eigen::Vector3d p_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_end = Eigen::Vector3d::Zero();
  Eigen::Quaterniond o_start = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond o_end = Eigen::Quaterniond::Identity();
  TrapezoidProfile profile;
  double t = 0.0;
  bool setpoint_done = false;
  double settle_s = 0.0;
};

namespace {

constexpr double kSettleWindowDeg = 0.005;  // exact-stop window before "reached"
constexpr double kSettleTimeoutS = 2.0;

}  // namespace

MotionExecutor::MotionExecutor(const GroundTruth& truth, const kuka::JointsDeg& start_deg)
    : truth_(truth), nominal_(truth.nominal), true_arm_(truth.truth), rng_(truth.config.seed + 1) {
  plan_end_ = q_cmd_ = q_cmd_prev_ = q_act_ = start_deg;
}

MotionExecutor::~MotionExecutor() = default;

void MotionExecutor::set_tool(int index, const kuka::KukaPose& T) {
  if (index > 0 && index < kFrames) tools_[static_cast<std::size_t>(index)] = T;
}
void MotionExecutor::set_base(int index, const kuka::KukaPose& T) {
  if (index > 0 && index < kFrames) bases_[static_cast<std::size_t>(index)] = T;
}

kuka::KukaPose MotionExecutor::flange_target(const SimMove& m) const {
  const Eigen::Isometry3d T = to_iso(bases_[static_cast<std::size_t>(m.base)]) * to_iso(m.target) *
                              to_iso(tools_[static_cast<std::size_t>(m.tool)]).inverse();
  return to_pose(T);
}

std::optional<std::string> MotionExecutor::enqueue(const SimMove& m, std::vector<MotionEvent>&) {
  if (m.tool < 0 || m.tool >= kFrames || m.base < 0 || m.base >= kFrames) {
    return "tool/base number out of range 0..16";
  }
  if (m.linear) {
    if (!(m.velocity > 0.0 && m.velocity <= 2000.0))
      return "LIN velocity must be in (0, 2000] mm/s";
    if (!(m.acceleration > 0.0 && m.acceleration <= 10000.0)) {
      return "LIN acceleration must be in (0, 10000] mm/s^2";
    }
  } else {
    if (!(m.velocity > 0.0 && m.velocity <= 100.0)) return "PTP velocity must be in (0, 100] %";
    if (!(m.acceleration > 0.0 && m.acceleration <= 100.0)) {
      return "PTP acceleration must be in (0, 100] %";
    }
  }
  if (!(m.blend_mm >= 0.0)) return "blending distance must be >= 0";
  const kuka::KukaPose goal = flange_target(m);
  auto seg = std::make_unique<Segment>();
  seg->move = m;
  seg->q_start = plan_end_;
  if (m.linear) {
    // The whole straight path must be reachable, as the KRC's path planning checks.
    const Eigen::Isometry3d A = to_iso(nominal_.forward(plan_end_));
    const Eigen::Isometry3d B = to_iso(goal);
    const Eigen::Quaterniond qa(A.linear()), qb(B.linear());
    kuka::JointsDeg seed = plan_end_;
    for (int k = 1; k <= 16; ++k) {
      const double s = k / 16.0;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = qa.slerp(s, qb).toRotationMatrix();
      T.translation() = (1 - s) * A.translation() + s * B.translation();
      const auto q = nominal_.inverse(to_pose(T), seed);
      if (!q) return "LIN path not reachable (workspace or axis limits)";
      seed = *q;
    }
    seg->q_end = seed;
  } else {
    const auto q = nominal_.inverse(goal, plan_end_);
    if (!q) return "target not reachable (workspace or axis limits)";
    seg->q_end = *q;
  }
  plan_end_ = seg->q_end;
  queue_.push_back(std::move(seg));
  return std::nullopt;
}

void MotionExecutor::begin(Segment& s) {
  const SimMove& m = s.move;
  s.q_last = s.q_start;
  if (m.linear) {
    const Eigen::Isometry3d A = to_iso(nominal_.forward(s.q_start));
    const Eigen::Isometry3d B = to_iso(flange_target(m));
    s.p_start = A.translation();
    s.p_end = B.translation();
    s.o_start = Eigen::Quaterniond(A.linear());
    s.o_end = Eigen::Quaterniond(B.linear());
    const double len = (s.p_end - s.p_start).norm();
    const double ang_deg = s.o_start.angularDistance(s.o_end) / detail::kDegToRad;
    const double dist = std::max(len, ang_deg * m.velocity / 90.0);  // <= 90 deg/s reorientation
    s.profile = TrapezoidProfile(dist, m.velocity, m.acceleration);
  } else {
    double longest = -1.0;
    for (std::size_t i = 0; i < 6; ++i) {
      const double d = std::abs(s.q_end[i] - s.q_start[i]);
      const TrapezoidProfile p(d, m.velocity / 100.0 * kAxisSpeedDegS[i],
                               m.acceleration / 100.0 * kAxisAccDegS2[i]);
      if (p.duration() > longest) {
        longest = p.duration();
        s.profile = p;
      }
    }
  }
  if (truth_.config.enabled) {
    std::normal_distribution<double> n(0.0, truth_.config.repeatability_sigma_deg);
    for (auto& v : rep_noise_) v = n(rng_);
  }
  active_tool_ = m.tool;
}

kuka::JointsDeg MotionExecutor::eval(Segment& s, bool& failed) {
  const double d = s.profile.distance();
  const double f = d > 0.0 ? s.profile.position(s.t) / d : 1.0;
  if (!s.move.linear) {
    kuka::JointsDeg q;
    for (std::size_t i = 0; i < 6; ++i) q[i] = s.q_start[i] + f * (s.q_end[i] - s.q_start[i]);
    return q;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.o_start.slerp(f, s.o_end).toRotationMatrix();
  T.translation() = (1 - f) * s.p_start + f * s.p_end;
  const auto q = nominal_.inverse(to_pose(T), s.q_last);
  if (!q) {
    failed = true;
    return s.q_last;
  }
  s.q_last = *q;
  return *q;
}

double MotionExecutor::remaining_mm(const Segment& s, const kuka::JointsDeg& q) const {
  const kuka::KukaPose a = nominal_.forward(q);
  const kuka::KukaPose b = nominal_.forward(s.q_end);
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm, a.z_mm - b.z_mm);
}

void MotionExecutor::stop(std::vector<MotionEvent>& events) {
  const auto fail = [&](const std::unique_ptr<Segment>& s) {
    if (s) events.push_back({s->move.id, MotionEvent::kError, "stopped by CbStop"});
  };
  fail(current_);
  fail(blending_);
  for (const auto& s : queue_) fail(s);
  current_.reset();
  blending_.reset();
  queue_.clear();
  plan_end_ = q_cmd_;  // the setpoint halts where it is; the servo brakes
}

void MotionExecutor::step(double dt, std::vector<MotionEvent>& events) {
  t_ += dt;
  if (!current_ && !queue_.empty()) {
    current_ = std::move(queue_.front());
    queue_.pop_front();
    begin(*current_);
    events.push_back({current_->move.id, MotionEvent::kStarted, {}});
  }
  const ImperfectionConfig& imp = truth_.config;
  const double rate =
      imp.enabled ? 1.0 + imp.velocity_ripple * std::sin(2.0 * M_PI * imp.ripple_hz * t_) : 1.0;
  if (current_) {
    bool failed = false;
    Segment& cur = *current_;
    cur.t += dt * rate;
    kuka::JointsDeg q = eval(cur, failed);
    if (blending_) {
      blending_->t += dt * rate;
      const kuka::JointsDeg q2 = eval(*blending_, failed);
      for (std::size_t i = 0; i < 6; ++i) q[i] += q2[i] - blending_->q_start[i];
    }
    if (failed) {
      events.push_back({cur.move.id, MotionEvent::kError, "path left the workspace during LIN"});
      current_.reset();
      stop(events);
    } else {
      q_cmd_ = q;
      if (cur.t >= cur.profile.duration()) {
        if (blending_) {
          current_ = std::move(blending_);  // "reached" was reported when the blend began
        } else {
          cur.setpoint_done = true;
          cur.settle_s += dt;
          double err = 0.0;
          for (std::size_t i = 0; i < 6; ++i) err = std::max(err, std::abs(q_act_[i] - q_cmd_[i]));
          if (err < kSettleWindowDeg || cur.settle_s > kSettleTimeoutS) {
            events.push_back({cur.move.id, MotionEvent::kReached, {}});
            current_.reset();
          }
        }
      } else if (!blending_ && cur.move.blend_mm > 0.0 && !queue_.empty() &&
                 cur.t >= 0.5 * cur.profile.duration() &&
                 remaining_mm(cur, q) <= cur.move.blend_mm) {
        blending_ = std::move(queue_.front());
        queue_.pop_front();
        blending_->q_start = cur.q_end;
        begin(*blending_);
        events.push_back({cur.move.id, MotionEvent::kReached, "approximated"});
        events.push_back({blending_->move.id, MotionEvent::kStarted, {}});
      }
    }
  }
  // Servo: second order toward the setpoint with partial velocity feed-forward.
  for (std::size_t i = 0; i < 6; ++i) {
    const double v_cmd = (q_cmd_[i] - q_cmd_prev_[i]) / dt;
    if (imp.enabled) {
      const double wn = 2.0 * M_PI * imp.servo_natural_hz;
      const double z = imp.servo_damping;
      const double ff = std::max(0.0, 1.0 - imp.path_lag_s * wn / (2.0 * z));
      const double acc =
          wn * wn * (q_cmd_[i] - q_act_[i]) + 2.0 * z * wn * (ff * v_cmd - v_act_[i]);
      v_act_[i] += acc * dt;
      q_act_[i] += v_act_[i] * dt;
      if (v_cmd > 1e-3) backlash_[i] = 0.5 * imp.backlash_deg;
      if (v_cmd < -1e-3) backlash_[i] = -0.5 * imp.backlash_deg;
    } else {
      v_act_[i] = v_cmd;
      q_act_[i] = q_cmd_[i];
    }
  }
  q_cmd_prev_ = q_cmd_;
}

kuka::JointsDeg MotionExecutor::true_axes_deg() const {
  kuka::JointsDeg q{};
  for (std::size_t i = 0; i < 6; ++i) {
    q[i] = q_act_[i] + axis_corr_[i];
    if (truth_.config.enabled) {
      q[i] += truth_.joint_offsets_deg[i] + backlash_[i] + rep_noise_[i];
    }
  }
  return q;
}

MotionSnapshot MotionExecutor::snapshot() const {
  MotionSnapshot s;
  s.t_sim_s = t_;
  s.q_cmd_deg = q_cmd_;
  s.q_act_deg = q_act_;
  const Eigen::Isometry3d tool = to_iso(tools_[static_cast<std::size_t>(active_tool_)]);
  s.r_sol = to_pose(to_iso(nominal_.forward(q_cmd_)) * tool);
  s.r_ist = to_pose(to_iso(nominal_.forward(q_act_)) * tool);
  s.q_true_deg = true_axes_deg();
  const Eigen::Isometry3d T = to_iso(true_arm_.forward(s.q_true_deg));
  s.true_flange = to_pose(T);
  s.true_tcp = to_pose(T * tool);
  s.moving = current_ != nullptr || !queue_.empty();
  s.queued = queue_.size() + (current_ ? 1 : 0) + (blending_ ? 1 : 0);
  return s;
}

TruthSample MotionExecutor::truth() const {
  TruthSample t;
  t.t_sim_s = t_;
  const Eigen::Isometry3d T = to_iso(true_arm_.forward(true_axes_deg()));
  t.T_robot_flange = to_pose(T);
  t.T_robot_tcp = to_pose(T * to_iso(tools_[static_cast<std::size_t>(active_tool_)]));
  return t;
}

}  // namespace cellbench::sim_krc
