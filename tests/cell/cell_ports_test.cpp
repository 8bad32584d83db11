// The device layer's robot and tracker ports against the in-process simulated cell (SimCellHost)
// over loopback: states and frames flow with host times, moves reach their target, stop halts,
// and link loss (tracker stall, EKI drop, RSI stop) is detected and recovers.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/cell/ndi_tracker_port.hpp"
#include "cellbench/cell/rsi_robot_port.hpp"
#include "cellbench/cell/sim_cell_host.hpp"
#include "cellbench/daemon/config_loader.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cellbench;  // NOLINT(google-build-using-namespace)
using Clock = std::chrono::steady_clock;
using nlohmann::json;

bool wait_for(const std::function<bool()>& cond, double timeout_s = 60.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return cond();
}

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

json sim_doc() {
  std::ifstream in(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json");
  std::ostringstream s;
  s << in.rdbuf();
  json doc = json::parse(s.str());
  doc["daemon"]["state_dir"] = fs::temp_directory_path().string();
  return doc;
}

Eigen::Isometry3d tracker_from_robot(const daemon::Config& c) {
  const auto& q = c.sim.truth.q_tracker_robot;
  const auto& t = c.sim.truth.t_tracker_robot_mm;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return T;
}

double distance_mm(const std::array<double, 6>& a, const kuka::KukaPose& b) {
  return std::sqrt((a[0] - b.x_mm) * (a[0] - b.x_mm) + (a[1] - b.y_mm) * (a[1] - b.y_mm) +
                   (a[2] - b.z_mm) * (a[2] - b.z_mm));
}

/// Waits for the single `done` call of a move.
struct MoveWaiter {
  std::promise<daemon::MoveOutcome> promise;
  std::future<daemon::MoveOutcome> future = promise.get_future();
  std::atomic<int> calls{0};
  daemon::RobotPort::MoveDone callback() {
    return [this](const daemon::MoveOutcome& o) {
      if (calls.fetch_add(1) == 0) promise.set_value(o);
    };
  }
  bool wait(double timeout_s = 60.0) {
    return future.wait_for(std::chrono::duration<double>(timeout_s)) == std::future_status::ready;
  }
};

class CellPorts : public ::testing::Test {
 protected:
  static constexpr double kTimeScale = 2.0;

  void SetUp() override {
    json doc = sim_doc();
    doc["sim"]["time_scale"] = kTimeScale;
    config_ = daemon::parse_config(doc.dump(), "test.json", fs::temp_directory_path());

    robot_ = std::make_unique<cell::RsiRobotPort>(cell::RsiRobotPortOptions::from_config(config_));
    robot_->start_rsi();
    host_ = std::make_unique<cell::SimCellHost>(
        cell::SimCellSettings::from_config(config_, robot_->rsi_port()));
    host_->start();
    robot_->start_eki(host_->eki_port());
    tracker_ =
        std::make_unique<cell::NdiTrackerPort>(cell::NdiTrackerPortOptions::from_config(config_));
    tracker_->start(host_->tracker_port());
  }

  void TearDown() override {
    if (tracker_) tracker_->shutdown();
    if (robot_) robot_->shutdown();
    if (host_) host_->stop();
  }

  kuka::MoveCommand ptp_from_current(double dx, double dy, double dz, double velocity_pct) {
    const auto cur = robot_->latest();
    EXPECT_TRUE(cur.has_value());
    kuka::MoveCommand cmd;
    cmd.type = kuka::MotionType::kPtp;
    cmd.target = kuka::KukaPose::from_array(cur->pose_robot);
    cmd.target.x_mm += dx;
    cmd.target.y_mm += dy;
    cmd.target.z_mm += dz;
    cmd.velocity = velocity_pct;
    cmd.acceleration = 50.0;
    return cmd;
  }

  daemon::Config config_;
  std::unique_ptr<cell::RsiRobotPort> robot_;
  std::unique_ptr<cell::SimCellHost> host_;
  std::unique_ptr<cell::NdiTrackerPort> tracker_;
};

TEST_F(CellPorts, RobotConnectsAndStatesFlowIntoTheHistory) {
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  EXPECT_EQ(robot_->problem(), "");
  ASSERT_TRUE(wait_for([&] { return robot_->stats().states >= 200; }));
  const auto last = robot_->latest();
  ASSERT_TRUE(last.has_value());
  EXPECT_LE(last->t_host_us, now_us());
  const auto h = robot_->history(last->t_host_us - 10'000'000, last->t_host_us);
  ASSERT_GE(h.size(), 100U);
  // IPOC rises, except where the KRC restarted RSI after a timeout (a loaded host can answer
  // late): then it starts over at the controller's first value.
  std::uint64_t restarts_seen = 0;
  for (std::size_t i = 1; i < h.size(); ++i) {
    ASSERT_GE(h[i].t_host_us, h[i - 1].t_host_us);
    if (h[i].ipoc <= h[i - 1].ipoc) {
      ++restarts_seen;
      EXPECT_EQ(h[i].ipoc, host_->settings().krc.rsi.first_ipoc);
    }
  }
  EXPECT_LE(restarts_seen, host_->rsi_restarts());
  EXPECT_EQ(h.back().ipoc, last->ipoc);
  // A window before any state is empty.
  EXPECT_TRUE(robot_->history(0, h.front().t_host_us - 60'000'000).empty());
  // RIst of the simulated KRC with TOOL_DATA[1] = identity is the flange pose: it matches the
  // controller's nominal model of the true arm within its imperfections (< 5 mm).
  const auto truth = host_->truth_at_host(last->t_host_us);
  ASSERT_TRUE(truth.has_value());
  EXPECT_LT(distance_mm(last->pose_robot, truth->flange), 5.0);
}

TEST_F(CellPorts, MoveReachesItsTargetAndDoneIsCalledOnce) {
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  const auto cmd = ptp_from_current(60.0, -40.0, -50.0, 30.0);
  MoveWaiter w;
  robot_->move(cmd, w.callback());
  ASSERT_TRUE(w.wait()) << "the move never ended";
  const auto out = w.future.get();
  EXPECT_EQ(out.kind, daemon::MoveOutcome::Kind::kReached) << out.text;
  ASSERT_TRUE(wait_for([&] {
    const auto l = robot_->latest();
    return l && distance_mm(l->pose_robot, cmd.target) < 0.1;
  })) << "RIst does not settle at the target";
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(w.calls.load(), 1);
  EXPECT_EQ(robot_->stats().moves_reached, 1U);
  EXPECT_EQ(robot_->stats().moves_sent, 1U);
}

TEST_F(CellPorts, LimitViolationsAreRejectedBeforeSending) {
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  auto cmd = ptp_from_current(0.0, 0.0, 0.0, 30.0);
  cmd.target.z_mm = config_.robot.limits.z_mm[1] + 10.0;
  bool called = false;
  EXPECT_THROW(robot_->move(cmd, [&](const daemon::MoveOutcome&) { called = true; }),
               kuka::EkiCommandRejected);
  EXPECT_FALSE(called);
  EXPECT_EQ(robot_->stats().moves_sent, 0U);
}

TEST_F(CellPorts, StopHaltsARunningMove) {
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  const auto start = robot_->latest()->pose_robot;
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kLin;
  cmd.target = kuka::KukaPose::from_array(start);
  cmd.target.y_mm += 400.0;
  cmd.velocity = 40.0;  // mm/s: 10 s of program time
  cmd.acceleration = 200.0;
  MoveWaiter w;
  robot_->move(cmd, w.callback());
  ASSERT_TRUE(wait_for([&] {
    const auto l = robot_->latest();
    return l && std::fabs(l->pose_robot[1] - start[1]) > 20.0;
  })) << "the robot did not start moving";
  robot_->stop();
  ASSERT_TRUE(w.wait()) << "the stopped move never ended";
  EXPECT_EQ(w.future.get().kind, daemon::MoveOutcome::Kind::kStopped);
  // Halted: the pose stops changing well short of the target.
  double y_prev = robot_->latest()->pose_robot[1];
  ASSERT_TRUE(wait_for([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const double y = robot_->latest()->pose_robot[1];
    const bool still = std::fabs(y - y_prev) < 0.01;
    y_prev = y;
    return still;
  }));
  EXPECT_LT(robot_->latest()->pose_robot[1], start[1] + 300.0);
  EXPECT_EQ(robot_->stats().moves_stopped, 1U);
}

TEST_F(CellPorts, TrackerFramesCarryHostTimesThatMatchTheTruth) {
  ASSERT_TRUE(wait_for([&] { return tracker_->connected(); })) << tracker_->problem();
  EXPECT_DOUBLE_EQ(tracker_->frame_rate_hz(), config_.tracker.frame_rate_hz * kTimeScale);
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  const Eigen::Isometry3d T = tracker_from_robot(config_);
  // The host/device offset is a minimum filter over the last 256 frames (NdiLinkConfig): let it
  // see a full window first, so that one fast reply has been among them also on a loaded host.
  const std::int64_t t_connected = now_us();
  ASSERT_TRUE(wait_for([&] {
    return tracker_->history("tcp_marker", t_connected, now_us()).size() >= 300;
  })) << "the tracker did not stream 300 frames";

  // Move while frames arrive: the marker observed at t_host_us must be where the truth says it
  // was at that host time (noise 0.01 mm; a host-time error of 1 ms moves it < 0.3 mm here).
  const std::int64_t t0 = now_us();
  MoveWaiter w;
  robot_->move(ptp_from_current(-80.0, 60.0, 40.0, 25.0), w.callback());
  ASSERT_TRUE(w.wait());
  EXPECT_EQ(w.future.get().kind, daemon::MoveOutcome::Kind::kReached);
  const std::int64_t t1 = now_us();
  const auto frames = tracker_->history("tcp_marker", t0, t1);
  ASSERT_GE(frames.size(), 20U);
  std::vector<double> errors;
  std::size_t moving = 0;
  for (const auto& f : frames) {
    EXPECT_LE(f.t_host_us, f.t_recv_us + 1000) << "a frame measured after it was received";
    EXPECT_LE(f.t_recv_us - f.t_host_us, 200'000) << "host time far behind the receive time";
    if (!f.visible) continue;
    const auto truth = host_->truth_at_host(f.t_host_us);
    if (!truth) continue;
    const Eigen::Vector3d expect =
        T * Eigen::Vector3d(truth->p_marker_robot_mm[0], truth->p_marker_robot_mm[1],
                            truth->p_marker_robot_mm[2]);
    const Eigen::Vector3d got(f.p_tracker_mm[0], f.p_tracker_mm[1], f.p_tracker_mm[2]);
    errors.push_back((got - expect).norm());
    const auto before = host_->truth_at_host(f.t_host_us - 20'000);
    if (before && std::fabs(before->flange.x_mm - truth->flange.x_mm) > 0.5) ++moving;
  }
  ASSERT_GE(errors.size(), 20U);
  EXPECT_GE(moving, 10U) << "frames taken while the robot moved";
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.3) << "median marker error (mm)";
  EXPECT_LT(errors[errors.size() * 9 / 10], 1.5) << "90th percentile marker error (mm)";

  // At rest the reference tool sits still and both tools are seen.
  const auto ref = tracker_->latest("reference");
  ASSERT_TRUE(ref.has_value());
  EXPECT_TRUE(ref->visible);
  EXPECT_FALSE(tracker_->latest("no_such_tool").has_value());
}

TEST_F(CellPorts, TrackerStallIsALinkLossThatRecovers) {
  ASSERT_TRUE(wait_for([&] { return tracker_->connected(); })) << tracker_->problem();
  sim_tracker::SimFault f;
  f.kind = sim_tracker::SimFault::Kind::kStall;
  f.duration_s = 2.0;
  host_->inject_tracker(f);
  ASSERT_TRUE(wait_for([&] { return !tracker_->connected(); })) << "the stall went unnoticed";
  EXPECT_NE(tracker_->problem(), "");
  ASSERT_TRUE(wait_for([&] { return tracker_->connected(); })) << tracker_->problem();
  EXPECT_GE(tracker_->stats().link_losses, 1U);
  EXPECT_EQ(tracker_->problem(), "");
}

TEST_F(CellPorts, EkiDropEndsTheRunningMoveAndReconnects) {
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kLin;
  cmd.target = kuka::KukaPose::from_array(robot_->latest()->pose_robot);
  cmd.target.z_mm -= 200.0;
  cmd.velocity = 20.0;
  cmd.acceleration = 100.0;
  MoveWaiter w;
  robot_->move(cmd, w.callback());
  ASSERT_TRUE(wait_for([&] { return robot_->stats().eki_connects >= 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  host_->drop_eki();
  ASSERT_TRUE(w.wait()) << "the move did not end on the drop";
  EXPECT_EQ(w.future.get().kind, daemon::MoveOutcome::Kind::kLinkLost);
  ASSERT_TRUE(wait_for([&] { return robot_->stats().link_losses >= 1; }));
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  EXPECT_GE(robot_->stats().eki_connects, 2U);
  // Moving again works after the reconnect.
  MoveWaiter again;
  robot_->move(ptp_from_current(0.0, 30.0, 0.0, 30.0), again.callback());
  ASSERT_TRUE(again.wait());
  EXPECT_EQ(again.future.get().kind, daemon::MoveOutcome::Kind::kReached);
}

TEST_F(CellPorts, RsiStopTimesTheKrcOutAndRsiRestarts) {
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  const std::uint16_t port = robot_->rsi_port();
  robot_->pause_rsi(1.0);
  ASSERT_TRUE(wait_for([&] { return !robot_->connected(); })) << "the RSI stop went unnoticed";
  ASSERT_TRUE(wait_for([&] { return host_->rsi_restarts() >= 1; }))
      << "the simulated KRC never timed out";
  ASSERT_TRUE(wait_for([&] { return robot_->connected(); })) << robot_->problem();
  EXPECT_EQ(robot_->rsi_port(), port) << "RSI re-opened on another port";
  EXPECT_GE(robot_->stats().rsi_restarts, 1U);
  const auto states = robot_->stats().states;
  ASSERT_TRUE(wait_for([&] { return robot_->stats().states > states + 50; }));
}

TEST_F(CellPorts, TheSimConfigCubeIsReachableAndInsideTheTrackerVolume) {
  // config/sim.json: the measuring point (tool.p_flange_tool_mm) is brought to every cube corner
  // with the tool 30-45 deg forward-down (straight down, the upper far corners are out of the
  // KR16's reach), and the marker is visible at each of them.
  ASSERT_TRUE(wait_for([&] { return robot_->connected() && tracker_->connected(); }));
  const auto& cube = config_.cube;
  const double h = cube.side_mm / 2.0;
  const std::array<std::array<double, 3>, 3> abcs{
      {{180.0, 45.0, 180.0}, {180.0, 30.0, 180.0}, {150.0, 45.0, 180.0}}};
  int k = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const auto& abc = abcs[static_cast<std::size_t>(corner % 3)];
    const Eigen::Vector3d p_mp(cube.centre_robot_mm[0] + ((corner & 1) ? h : -h),
                               cube.centre_robot_mm[1] + ((corner & 2) ? h : -h),
                               cube.centre_robot_mm[2] + ((corner & 4) ? h : -h));
    const Eigen::Isometry3d R = calib::pose_from_kuka_xyzabc(0, 0, 0, abc[0], abc[1], abc[2]);
    const Eigen::Vector3d p_flange =
        p_mp - R.linear() * Eigen::Vector3d(config_.tool.p_flange_tool_mm[0],
                                            config_.tool.p_flange_tool_mm[1],
                                            config_.tool.p_flange_tool_mm[2]);
    kuka::MoveCommand cmd;
    cmd.type = kuka::MotionType::kPtp;
    cmd.target = {p_flange.x(), p_flange.y(), p_flange.z(), abc[0], abc[1], abc[2]};
    cmd.velocity = 100.0;
    cmd.acceleration = 100.0;
    MoveWaiter w;
    robot_->move(cmd, w.callback());
    ASSERT_TRUE(w.wait());
    const auto out = w.future.get();
    ASSERT_EQ(out.kind, daemon::MoveOutcome::Kind::kReached)
        << "corner " << corner << " at flange " << p_flange.transpose() << ": " << out.text;
    const std::int64_t t_reached = now_us();
    ASSERT_TRUE(wait_for([&] {
      const auto f = tracker_->latest("tcp_marker");
      return f && f->t_host_us > t_reached + 100'000;
    }));
    const auto f = tracker_->latest("tcp_marker");
    EXPECT_TRUE(f->visible) << "corner " << corner << " is outside the tracker volume";
    ++k;
  }
  EXPECT_EQ(k, 8);
}

TEST(CellPortsOptions, FromConfigMapsLimitsToolsAndTimeScale) {
  json doc = sim_doc();
  doc["sim"]["time_scale"] = 4.0;
  doc["robot"]["eki"]["tool"] = 3;
  doc["robot"]["eki"]["base"] = 2;
  doc["robot"]["limits"]["z_mm"] = json::array({100.0, 1500.0});
  const auto c = daemon::parse_config(doc.dump(), "test.json", fs::temp_directory_path());
  const auto r = cell::RsiRobotPortOptions::from_config(c);
  EXPECT_EQ(r.tool, 3);
  EXPECT_EQ(r.base, 2);
  EXPECT_DOUBLE_EQ(r.eki.limits.z_min_mm, 100.0);
  EXPECT_DOUBLE_EQ(r.eki.limits.z_max_mm, 1500.0);
  EXPECT_EQ(r.rsi.bind_host, "127.0.0.1");
  const auto t = cell::NdiTrackerPortOptions::from_config(c);
  EXPECT_DOUBLE_EQ(t.time_scale, 4.0);
  ASSERT_EQ(t.tools.size(), 2U);
  EXPECT_EQ(t.tools[0].handle, 0x0A);
  const auto s = cell::SimCellSettings::from_config(c, 40000);
  EXPECT_EQ(s.krc.rsi.ethernet.port, 40000);
  EXPECT_DOUBLE_EQ(s.krc.time_scale, 4.0);
  EXPECT_DOUBLE_EQ(s.p_flange_marker_mm[2],
                   c.tool.p_flange_tool_mm[2] + c.sim.truth.marker_offset_error_mm[2]);
  ASSERT_EQ(s.tracker.tools.size(), 2U);
  EXPECT_TRUE(s.tracker.tools[0].on_robot);
  EXPECT_FALSE(s.tracker.tools[1].on_robot);
  EXPECT_DOUBLE_EQ(s.tracker.tools[0].T_tcp_target.p_mm[0], s.p_flange_marker_mm[0]);
}

}  // namespace
