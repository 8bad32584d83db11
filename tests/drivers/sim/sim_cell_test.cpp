// The simulated tracker observing the simulated KRC (KrcTruthAdapter): the real tracker driver
// polls a TrackerSimServer fed by the adapter over loopback while the real EKI client moves the
// robot; every tracker sample must equal T_tracker_robot * (true TCP at the frame's simulated
// time) * T_tcp_target within the measurement noise.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/kuka/eki_client.hpp"
#include "cellbench/sim_cell/krc_truth_adapter.hpp"
#include "cellbench/sim_krc/kr16_kinematics.hpp"
#include "cellbench/sim_krc/sim_krc.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"
#include "cellbench/tracker/ndi_link.hpp"
#include "cellbench/tracker/tcp_transport.hpp"

namespace {

using namespace cellbench;  // NOLINT(google-build-using-namespace)
using Clock = std::chrono::steady_clock;

bool wait_for(const std::function<bool()>& cond, double timeout_s = 60.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return cond();
}

Eigen::Isometry3d iso(const sim_tracker::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.q[0], p.q[1], p.q[2], p.q[3]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.p_mm[0], p.p_mm[1], p.p_mm[2]);
  return T;
}

Eigen::Isometry3d iso(const kuka::KukaPose& k) {
  return calib::pose_from_kuka_xyzabc(k.x_mm, k.y_mm, k.z_mm, k.a_deg, k.b_deg, k.c_deg);
}

/// A KRC truth source with a fixed history [t_begin, t_end] and a settable clock, for the
/// adapter's missing-truth rules.
class FakeKrcTruth final : public sim_krc::TruthSource {
 public:
  FakeKrcTruth(double t_begin, double t_end, kuka::KukaPose pose)
      : t_begin_(t_begin), t_end_(t_end), pose_(pose) {}
  double now_s() const override { return t_end_; }
  std::optional<sim_krc::TruthSample> truth_at(double t) const override {
    if (t < t_begin_ || t > t_end_) return std::nullopt;
    return sim_krc::TruthSample{t, pose_, pose_};
  }

 private:
  double t_begin_, t_end_;
  kuka::KukaPose pose_;
};

TEST(KrcTruthAdapter, ConvertsKukaAbcToQuaternionWFirst) {
  // A = 90 deg about z: q = (cos 45, 0, 0, sin 45).
  const auto p = sim_cell::KrcTruthAdapter::to_tracker_pose({10.0, -20.0, 30.0, 90.0, 0.0, 0.0});
  EXPECT_NEAR(p.q[0], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(p.q[1], 0.0, 1e-12);
  EXPECT_NEAR(p.q[2], 0.0, 1e-12);
  EXPECT_NEAR(p.q[3], std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(p.p_mm[0], 10.0);
  EXPECT_DOUBLE_EQ(p.p_mm[1], -20.0);
  EXPECT_DOUBLE_EQ(p.p_mm[2], 30.0);
  // C = 180 deg (tool pointing down): q = (0, 1, 0, 0) up to sign; w >= 0 always.
  const auto down = sim_cell::KrcTruthAdapter::to_tracker_pose({0, 0, 0, 0.0, 0.0, 180.0});
  EXPECT_NEAR(std::fabs(down.q[1]), 1.0, 1e-12);
  EXPECT_GE(down.q[0], 0.0);
  // A general rotation round-trips through the rotation matrix of the KUKA convention.
  const kuka::KukaPose k{1.0, 2.0, 3.0, 30.0, -20.0, 110.0};
  const auto g = sim_cell::KrcTruthAdapter::to_tracker_pose(k);
  EXPECT_TRUE(iso(g).isApprox(iso(k), 1e-12));
}

TEST(KrcTruthAdapter, OutsideTheHistoryIsMissingNotInvented) {
  const kuka::KukaPose pose{100.0, 0.0, 900.0, 0.0, 0.0, 180.0};
  const auto krc = std::make_shared<FakeKrcTruth>(5.0, 10.0, pose);
  const sim_cell::KrcTruthAdapter adapter(krc, 0.01);
  ASSERT_TRUE(adapter.observe(7.0).has_value());
  EXPECT_DOUBLE_EQ(adapter.observe(7.0)->p_mm[2], 900.0);
  EXPECT_FALSE(adapter.observe(1.0).has_value()) << "older than the history";
  EXPECT_FALSE(adapter.observe(10.5).has_value()) << "not simulated within the wait";
  EXPECT_DOUBLE_EQ(adapter.clock()(), 10.0) << "the tracker runs on the KRC's clock";
  // The non-optional accessor falls back to the last observed pose.
  EXPECT_DOUBLE_EQ(adapter.T_robot_tcp(1.0).p_mm[0], 100.0);
}

class SimCell : public ::testing::Test {
 protected:
  static constexpr double kRateHz = 250.0;
  static constexpr double kNoiseMm = 0.01;
  // Bound on |measured - expected| (mm): 10 sigma of the per-axis noise plus the 0.01 mm
  // resolution of the TX position fields.
  static constexpr double kBoundMm = 10.0 * kNoiseMm + 0.01;

  void SetUp() override {
    sim_krc::SimKrcConfig kc;
    kc.time_scale = 2.0;  // simulated time runs twice as fast: the tracker must follow it
    kc.rsi_enabled = false;
    kc.eki_port = 0;
    kc.imperfections.seed = 5;
    krc_ = std::make_shared<sim_krc::SimKrc>(kc);
    krc_->start();

    sim_tracker::SimTrackerConfig tc;
    tc.seed = 3;
    tc.noise_mm = kNoiseMm;
    tc.frame_rate_hz = kRateHz;
    // T_tracker_robot: 90 deg about z, then (300, -150, -2400) mm.
    tc.T_tracker_robot.q = {std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};
    tc.T_tracker_robot.p_mm = {300.0, -150.0, -2400.0};
    tc.volume.min_mm = {-1e5, -1e5, -1e5};
    tc.volume.max_mm = {1e5, 1e5, 1e5};
    tc.tools.clear();
    sim_tracker::SimTool robot;
    robot.handle = 0x0A;
    robot.T_tcp_target.q = {std::cos(0.2), std::sin(0.2), 0.0, 0.0};
    robot.T_tcp_target.p_mm = {20.0, -10.0, 50.0};
    tc.tools.push_back(robot);
    T_tracker_robot_ = iso(tc.T_tracker_robot);
    T_tcp_target_ = iso(robot.T_tcp_target);

    auto adapter = std::make_shared<sim_cell::KrcTruthAdapter>(krc_);
    tracker_ = std::make_unique<sim_tracker::TrackerSimServer>(
        tc, adapter, sim_tracker::TrackerSimServer::Link::kTcp, 0, adapter->clock());
    tracker_->start();

    tracker::NdiLinkConfig lc;
    lc.frame_period_s = 1.0 / kRateHz;
    lc.session.reply_timeout = std::chrono::milliseconds(1000);
    lc.queue_capacity = 100000;
    const std::uint16_t port = tracker_->tcp_port();
    link_ = std::make_unique<tracker::NdiLink>(
        [port] { return std::make_unique<tracker::TcpTransport>("127.0.0.1", port); }, lc);
    link_->start();

    kuka::EkiClientConfig cc;
    cc.port = krc_->eki_port();
    cc.limits.z_min_mm = 100.0;
    eki_ = std::make_unique<kuka::EkiClient>(cc);
    eki_->start();
    ASSERT_TRUE(eki_->wait_connected(10.0));
  }
  void TearDown() override {
    if (eki_) eki_->shutdown();
    if (link_) link_->stop();
    if (tracker_) tracker_->stop();
    if (krc_) krc_->stop();
  }

  /// Checks every queued sample against the KRC's truth at the frame's simulated time.
  void drain() {
    while (auto s = link_->samples().pop(std::chrono::milliseconds(0))) {
      const double t_sim_s = static_cast<double>(s->frame_raw) / kRateHz;
      // The frame time is KRC simulated time: at most a reply's delay before the simulated time
      // at which the driver received it (host steady clock mapped through the KRC's SimClock).
      const double t_recv_sim_s =
          krc_->clock().to_sim_s(Clock::time_point(std::chrono::duration_cast<Clock::duration>(
              std::chrono::microseconds(s->t_host_recv_us))));
      min_lag_s_ = std::min(min_lag_s_, t_recv_sim_s - t_sim_s);
      max_lag_s_ = std::max(max_lag_s_, t_recv_sim_s - t_sim_s);
      for (const auto& tool : s->tools) {
        if (tool.handle != 0x0A) continue;
        if (tool.status != tracker::ToolStatus::kValid) {
          ++missing_;
          continue;
        }
        const auto truth = krc_->truth_at(t_sim_s);
        if (!truth) {
          ++unverifiable_;
          continue;
        }
        const Eigen::Isometry3d expect = T_tracker_robot_ * iso(truth->T_robot_tcp) * T_tcp_target_;
        const Eigen::Vector3d p(tool.p_tracker_tool_mm[0], tool.p_tracker_tool_mm[1],
                                tool.p_tracker_tool_mm[2]);
        const double err_mm = (p - expect.translation()).norm();
        const Eigen::Quaterniond q_expect(expect.linear());
        const Eigen::Quaterniond q(tool.q_tracker_tool[0], tool.q_tracker_tool[1],
                                   tool.q_tracker_tool[2], tool.q_tracker_tool[3]);
        const double dot = std::fabs(q.normalized().dot(q_expect));
        max_err_mm_ = std::max(max_err_mm_, err_mm);
        if ((err_mm > kBoundMm || dot < 0.9999) && failure_.empty()) {
          failure_ = "frame " + std::to_string(s->frame_raw) + " (t_sim " +
                     std::to_string(t_sim_s) + " s): off by " + std::to_string(err_mm) +
                     " mm, |q.q_true| " + std::to_string(dot);
        }
        ++checked_;
        // Moving: the true TCP went more than 0.05 mm in the 20 ms (simulated) before the frame.
        const auto before = krc_->truth_at(t_sim_s - 0.02);
        if (before &&
            (iso(before->T_robot_tcp).translation() - iso(truth->T_robot_tcp).translation())
                    .norm() > 0.05) {
          ++checked_moving_;
        }
      }
    }
  }

  std::shared_ptr<sim_krc::SimKrc> krc_;
  std::unique_ptr<sim_tracker::TrackerSimServer> tracker_;
  std::unique_ptr<tracker::NdiLink> link_;
  std::unique_ptr<kuka::EkiClient> eki_;
  Eigen::Isometry3d T_tracker_robot_;
  Eigen::Isometry3d T_tcp_target_;
  std::size_t checked_ = 0;
  std::size_t checked_moving_ = 0;
  std::size_t missing_ = 0;
  std::size_t unverifiable_ = 0;
  double max_err_mm_ = 0.0;
  double min_lag_s_ = std::numeric_limits<double>::infinity();
  double max_lag_s_ = -std::numeric_limits<double>::infinity();
  std::string failure_;
};

TEST_F(SimCell, TrackerSamplesAreTheKrcTrueTcpThroughTheBaseTransformWhileMoving) {
  // At rest first.
  ASSERT_TRUE(wait_for([&] {
    drain();
    return checked_ >= 50;
  })) << link_->last_error();
  const std::size_t moving_before = checked_moving_;

  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kPtp;
  cmd.target = sim_krc::Kr16Kinematics(sim_krc::Kr16Parameters::nominal())
                   .forward({25.0, -65.0, 90.0, 15.0, 50.0, 10.0});
  cmd.velocity = 10;
  cmd.acceleration = 50;
  auto fut = eki_->move(cmd);
  bool done = false;
  ASSERT_TRUE(wait_for([&] {
    drain();
    done = done || fut.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
    return done;
  })) << "the move did not finish";
  EXPECT_EQ(fut.get().outcome, kuka::MotionResult::kReached);
  drain();

  EXPECT_EQ(failure_, "") << "max error " << max_err_mm_ << " mm";
  // Frames run on the KRC's clock (twice real time here), not on the tracker's host clock.
  EXPECT_GE(min_lag_s_, -1e-3) << "a frame from the future";
  EXPECT_LE(max_lag_s_, 0.3) << "frame times lag the KRC's simulated time";
  EXPECT_LE(max_err_mm_, kBoundMm);
  EXPECT_GE(checked_moving_ - moving_before, 50U) << "samples taken while the robot moved";
  EXPECT_LE(missing_, checked_ / 20) << "truth missing for more than 5% of the frames";
  EXPECT_EQ(unverifiable_, 0U);
  EXPECT_EQ(link_->stats().crc_errors, 0U);
}

}  // namespace
