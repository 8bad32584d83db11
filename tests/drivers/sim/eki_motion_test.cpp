// The EKI driver (EkiClient) commanding the simulated KRC over loopback TCP.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "cellbench/kuka/eki_client.hpp"
#include "cellbench/sim_krc/kr16_kinematics.hpp"
#include "cellbench/sim_krc/sim_krc.hpp"

namespace {

using namespace cellbench;
using Clock = std::chrono::steady_clock;
using kuka::MotionResult;

bool wait_for(const std::function<bool()>& cond, double timeout_s = 30.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return cond();
}

double dist_mm(const kuka::KukaPose& a, const kuka::KukaPose& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm, a.z_mm - b.z_mm);
}

class EkiMotion : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_krc::SimKrcConfig cfg;
    cfg.time_scale = 10.0;
    cfg.rsi_enabled = false;
    cfg.eki_port = 0;
    cfg.imperfections.seed = 11;
    configure(cfg);
    sim_ = std::make_unique<sim_krc::SimKrc>(cfg);
    sim_->start();
    kuka::EkiClientConfig cc;
    cc.port = sim_->eki_port();
    cc.limits.z_min_mm = 100.0;
    client_ = std::make_unique<kuka::EkiClient>(cc);
    client_->start();
    ASSERT_TRUE(client_->wait_connected(10.0));
  }
  virtual void configure(sim_krc::SimKrcConfig&) {}
  void TearDown() override {
    client_->shutdown();
    sim_->stop();
  }

  kuka::KukaPose pose_of(const kuka::JointsDeg& q) {
    return sim_krc::Kr16Kinematics(sim_krc::Kr16Parameters::nominal()).forward(q);
  }

  static MotionResult get(std::future<MotionResult>& f, double timeout_s = 60.0) {
    if (f.wait_for(std::chrono::duration<double>(timeout_s)) != std::future_status::ready) {
      ADD_FAILURE() << "no result in time";
      return {};
    }
    return f.get();
  }

  std::unique_ptr<sim_krc::SimKrc> sim_;
  std::unique_ptr<kuka::EkiClient> client_;
};

TEST_F(EkiMotion, PtpReachesTargetWithEventsInOrder) {
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kPtp;
  cmd.target = pose_of({20, -70, 95, 10, 45, 5});
  cmd.velocity = 50;
  cmd.acceleration = 100;
  cmd.tool = 0;
  std::vector<kuka::EkiEvent> events;  // written on the client's I/O thread, read after get()
  auto fut = client_->move(cmd, [&](const kuka::EkiStateMessage& m) { events.push_back(m.event); });
  const MotionResult r = get(fut);
  ASSERT_EQ(r.outcome, MotionResult::kReached) << r.text;
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0], kuka::EkiEvent::kAccepted);
  EXPECT_EQ(events[1], kuka::EkiEvent::kStarted);
  EXPECT_EQ(events[2], kuka::EkiEvent::kReached);
  EXPECT_LT(dist_mm(r.last_state.pose, cmd.target), 0.2);  // exact-stop window
  const auto s = sim_->snapshot();
  EXPECT_LT(dist_mm(s.r_sol, cmd.target), 1e-3);
  // The true arm differs from what the controller reports (kinematic errors), but not wildly.
  const double truth_err = dist_mm(s.true_tcp, s.r_ist);
  EXPECT_GT(truth_err, 0.01);
  EXPECT_LT(truth_err, 5.0);
  // The truth history: at rest (1 s of simulated time later) it holds the same true pose.
  const double t0 = sim_->now_s();
  ASSERT_TRUE(wait_for([&] { return sim_->now_s() > t0 + 1.0; }));
  const auto rest = sim_->snapshot();
  const auto t = sim_->truth_at(rest.t_sim_s - 0.01);
  ASSERT_TRUE(t.has_value());
  EXPECT_LT(dist_mm(t->T_robot_tcp, rest.true_tcp), 0.01);
  EXPECT_FALSE(sim_->truth_at(rest.t_sim_s + 10.0).has_value());
}

TEST_F(EkiMotion, LinFollowsAStraightLine) {
  const auto start = sim_->snapshot().r_sol;
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kLin;
  cmd.target = start;
  cmd.target.x_mm += 150.0;
  cmd.target.y_mm -= 100.0;
  cmd.target.z_mm -= 50.0;
  cmd.velocity = 200;
  cmd.acceleration = 1000;
  cmd.tool = 0;
  auto fut = client_->move(cmd);
  double max_off_line = 0.0;
  while (fut.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready) {
    const auto p = sim_->snapshot().r_sol;
    // Distance of the setpoint from the segment start -> target.
    const double d[3] = {cmd.target.x_mm - start.x_mm, cmd.target.y_mm - start.y_mm,
                         cmd.target.z_mm - start.z_mm};
    const double v[3] = {p.x_mm - start.x_mm, p.y_mm - start.y_mm, p.z_mm - start.z_mm};
    const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double f = (v[0] * d[0] + v[1] * d[1] + v[2] * d[2]) / dd;
    max_off_line =
        std::max(max_off_line, std::hypot(v[0] - f * d[0], v[1] - f * d[1], v[2] - f * d[2]));
  }
  const MotionResult r = fut.get();
  ASSERT_EQ(r.outcome, MotionResult::kReached) << r.text;
  EXPECT_LT(max_off_line, 0.01);
  EXPECT_LT(dist_mm(sim_->snapshot().r_sol, cmd.target), 1e-3);
}

TEST_F(EkiMotion, StopHaltsAMove) {
  const auto start = sim_->snapshot().r_sol;
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kLin;
  cmd.target = start;
  cmd.target.y_mm += 400.0;
  cmd.velocity = 50;  // 8 s of simulated time
  cmd.acceleration = 500;
  cmd.tool = 0;
  std::atomic<bool> started{false};
  auto fut = client_->move(cmd, [&](const kuka::EkiStateMessage& m) {
    if (m.event == kuka::EkiEvent::kStarted) started = true;
  });
  ASSERT_TRUE(wait_for([&] { return started.load(); }));
  ASSERT_TRUE(wait_for([&] { return dist_mm(sim_->snapshot().r_sol, start) > 20.0; }));
  auto stop = client_->stop_motion();
  const MotionResult r = get(fut);
  EXPECT_EQ(r.outcome, MotionResult::kError);
  EXPECT_NE(r.text.find("stopped"), std::string::npos) << r.text;
  EXPECT_EQ(get(stop).outcome, MotionResult::kReached);
  const auto halted = sim_->snapshot().r_sol;
  EXPECT_GT(dist_mm(halted, cmd.target), 100.0);
  // The setpoint stays where it halted; wait 0.5 s of simulated time.
  const double t0 = sim_->now_s();
  ASSERT_TRUE(wait_for([&] { return sim_->now_s() > t0 + 0.5; }));
  EXPECT_LT(dist_mm(sim_->snapshot().r_sol, halted), 1e-9);
  EXPECT_FALSE(sim_->snapshot().moving);
}

TEST_F(EkiMotion, LimitViolationsNeverReachTheController) {
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kLin;
  cmd.target = sim_->snapshot().r_sol;
  cmd.target.z_mm = 50.0;  // below the envelope floor (100 mm)
  cmd.velocity = 100;
  cmd.acceleration = 100;
  try {
    client_->move(cmd);
    FAIL() << "accepted a target outside the envelope";
  } catch (const kuka::EkiCommandRejected& e) {
    EXPECT_NE(std::string(e.what()).find("target Z"), std::string::npos) << e.what();
  }
  cmd.target.z_mm = 800.0;
  cmd.velocity = 5000;  // above the LIN limit
  EXPECT_THROW(client_->move(cmd), kuka::EkiCommandRejected);
  cmd.velocity = 100;
  cmd.blend_mm = -1;
  EXPECT_THROW(client_->move(cmd), kuka::EkiCommandRejected);
  EXPECT_FALSE(sim_->snapshot().moving);
  EXPECT_EQ(sim_->snapshot().queued, 0u);
}

TEST_F(EkiMotion, UnreachableTargetIsAnErrorFromTheController) {
  kuka::MoveCommand cmd;
  cmd.type = kuka::MotionType::kPtp;
  cmd.target = {1650, 1650, 1900, 0, 0, 0};  // inside the box, outside the arm's reach
  cmd.velocity = 20;
  cmd.acceleration = 20;
  cmd.tool = 0;
  auto fut = client_->move(cmd);
  const MotionResult r = get(fut);
  EXPECT_EQ(r.outcome, MotionResult::kError);
  EXPECT_NE(r.text.find("not reachable"), std::string::npos) << r.text;
}

// Without imperfections the true TCP is the commanded one, so the truth history shows the path.
class EkiMotionIdeal : public EkiMotion {
  void configure(sim_krc::SimKrcConfig& cfg) override { cfg.imperfections.enabled = false; }
};

TEST_F(EkiMotionIdeal, BlendedCornerIsRounded) {
  const auto start = sim_->snapshot().r_sol;
  // A slow lead-in (10 s simulated = 1 s real) so that both corner moves are queued in the
  // controller before the blended one starts, however loaded the machine: a KRC, too, can only
  // blend into a motion its advance run already knows.
  kuka::MoveCommand lead;
  lead.type = kuka::MotionType::kLin;
  lead.target = start;
  lead.target.y_mm -= 100;
  lead.velocity = 10;
  lead.acceleration = 2000;
  lead.blend_mm = 0;
  lead.tool = 0;
  kuka::MoveCommand a = lead;
  a.target.x_mm += 100;
  a.velocity = 200;
  a.blend_mm = 20;
  kuka::MoveCommand b = a;
  b.target.y_mm += 100;
  b.blend_mm = 0;
  const double t_begin = sim_->snapshot().t_sim_s;
  auto flead = client_->move(lead);
  auto fa = client_->move(a);
  auto fb = client_->move(b);
  EXPECT_EQ(get(flead).outcome, MotionResult::kReached);
  const auto ra = get(fa);
  EXPECT_EQ(ra.outcome, MotionResult::kReached);
  EXPECT_EQ(ra.text, "approximated");
  EXPECT_EQ(get(fb).outcome, MotionResult::kReached);
  const double t_end = sim_->snapshot().t_sim_s;
  double closest = 1e9;
  for (double t = t_begin; t <= t_end; t += 0.001) {
    if (const auto s = sim_->truth_at(t))
      closest = std::min(closest, dist_mm(s->T_robot_tcp, a.target));
  }
  EXPECT_GT(closest, 1.0);  // the corner was cut
  EXPECT_LT(closest, 20.0);
}

TEST_F(EkiMotion, ReconnectsAfterTheControllerDropsTheConnection) {
  EXPECT_EQ(client_->connects(), 1u);
  kuka::MoveCommand cmd;
  cmd.target = pose_of({5, -80, 100, 0, 60, 0});
  cmd.velocity = 50;
  cmd.acceleration = 100;
  cmd.tool = 0;
  auto first = client_->move(cmd);  // a round trip: the server has surely accepted us
  ASSERT_EQ(get(first).outcome, MotionResult::kReached);
  sim_->drop_eki_client();
  ASSERT_TRUE(wait_for([&] { return client_->connects() >= 2 && client_->connected(); }));
  cmd.target = pose_of({-5, -80, 100, 0, 60, 0});
  auto fut = client_->move(cmd);
  EXPECT_EQ(get(fut).outcome, MotionResult::kReached);
}

}  // namespace
