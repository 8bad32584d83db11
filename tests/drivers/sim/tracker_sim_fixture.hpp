#pragma once
// Shared set-up of the driver-against-simulator tests: a simulated tracker holding a known pose,
// and helpers that wait on conditions (never on fixed sleeps).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "cellbench/sim_tracker/scripted_trajectory.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"
#include "cellbench/tracker/ndi_link.hpp"
#include "cellbench/tracker/serial_transport.hpp"
#include "cellbench/tracker/tcp_transport.hpp"

namespace cellbench::test {

namespace sim = cellbench::sim_tracker;
namespace trk = cellbench::tracker;

/// Polls `pred` every few ms until it holds or `deadline` passes.
inline bool wait_for(const std::function<bool()>& pred,
                     std::chrono::milliseconds deadline = std::chrono::milliseconds(15000)) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

/// The robot holds T_robot_tcp = (500, 0, 800) mm, tool pointing down; the target sits 50 mm
/// along the tool z axis; T_tracker_robot = translation (0, 0, -2000). So the target is at
/// (500, 0, -1250) in the tracker frame with q = (0, 1, 0, 0).
inline constexpr std::array<double, 3> kTargetInTracker{500.0, 0.0, -1250.0};
inline constexpr std::array<double, 3> kReferenceInTracker{-300.0, 200.0, -1800.0};

inline sim::SimTrackerConfig default_sim_config() {
  sim::SimTrackerConfig c;
  c.seed = 7;
  c.noise_mm = 0.01;
  c.frame_rate_hz = 250.0;
  c.T_tracker_robot.p_mm = {0.0, 0.0, -2000.0};
  c.tools.clear();
  sim::SimTool robot;
  robot.handle = 0x0A;
  robot.T_tcp_target.p_mm = {0.0, 0.0, 50.0};
  c.tools.push_back(robot);
  sim::SimTool ref;
  ref.handle = 0x0B;
  ref.on_robot = false;
  ref.T_tracker_target.p_mm = kReferenceInTracker;
  c.tools.push_back(ref);
  return c;
}

inline std::shared_ptr<const sim::TruthSource> hold_truth() {
  sim::Pose p;
  p.q = {0.0, 1.0, 0.0, 0.0};
  p.p_mm = {500.0, 0.0, 800.0};
  return sim::ScriptedTrajectory::hold(p);
}

/// One link/format combination the driver is tested over.
struct Case {
  sim::TrackerSimServer::Link link;
  bool bx;
};

/// Every combination: TCP and pty, TX and BX.
inline auto all_link_cases() {
  return ::testing::Values(Case{sim::TrackerSimServer::Link::kTcp, false},
                           Case{sim::TrackerSimServer::Link::kTcp, true},
                           Case{sim::TrackerSimServer::Link::kPty, false},
                           Case{sim::TrackerSimServer::Link::kPty, true});
}

/// Test-name suffix of a case: TcpTx, TcpBx, PtyTx, PtyBx.
inline std::string link_case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(info.param.link == sim::TrackerSimServer::Link::kTcp ? "Tcp" : "Pty") +
         (info.param.bx ? "Bx" : "Tx");
}

inline trk::NdiLinkConfig fast_link_config() {
  trk::NdiLinkConfig c;
  c.frame_period_s = 1.0 / 250.0;
  c.session.reset_timeout = std::chrono::milliseconds(1500);
  c.session.init_timeout = std::chrono::milliseconds(1500);
  c.session.command_timeout = std::chrono::milliseconds(1000);
  // Generous: a reply that is merely late on a loaded machine must not look like a fault.
  c.session.reply_timeout = std::chrono::milliseconds(1000);
  c.session.comm_switch_delay = std::chrono::milliseconds(5);
  c.session.command_retries = 1;
  c.open_timeout = std::chrono::milliseconds(500);
  c.backoff_initial = std::chrono::milliseconds(20);
  c.backoff_max = std::chrono::milliseconds(200);
  c.max_consecutive_failures = 4;
  c.queue_capacity = 100000;
  return c;
}

inline trk::NdiLink::TransportFactory tcp_factory(std::uint16_t port) {
  return [port] { return std::make_unique<trk::TcpTransport>("127.0.0.1", port); };
}

inline trk::NdiLink::TransportFactory serial_factory(const std::string& path) {
  return [path] { return std::make_unique<trk::SerialTransport>(path, 9600); };
}

inline double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

/// Checks one sample against the truth; returns a failure text or "" when it is right.
inline std::string check_sample(const trk::TrackerSample& s) {
  for (const auto& t : s.tools) {
    if (t.status != trk::ToolStatus::kValid) continue;
    const auto& expect = t.handle == 0x0A ? kTargetInTracker : kReferenceInTracker;
    if (distance(t.p_tracker_tool_mm, expect) > 0.1) {
      return "handle " + std::to_string(t.handle) + " off by " +
             std::to_string(distance(t.p_tracker_tool_mm, expect)) + " mm";
    }
    const double dot =
        t.handle == 0x0A ? std::fabs(t.q_tracker_tool[1]) : std::fabs(t.q_tracker_tool[0]);
    if (dot < 0.9999) return "handle " + std::to_string(t.handle) + " wrong orientation";
  }
  return "";
}

/// Drains the queue, checking every sample and the frame order; counts them.
struct SampleChecker {
  std::size_t count = 0;
  std::size_t missing_records = 0;
  std::uint64_t last_frame = 0;
  std::uint32_t last_session = 0;
  std::uint32_t sessions_seen = 0;
  bool raw_wrapped = false;
  std::uint32_t last_raw = 0;
  std::string first_failure;

  void drain(trk::SampleQueue& q) {
    while (auto s = q.pop(std::chrono::milliseconds(0))) take(*s);
  }
  void take(const trk::TrackerSample& s) {
    const std::string f = check_sample(s);
    if (!f.empty() && first_failure.empty()) first_failure = f;
    if (s.session != last_session) {
      ++sessions_seen;
      last_session = s.session;
    } else {
      if (s.frame <= last_frame && first_failure.empty()) first_failure = "frame not increasing";
      if (s.frame_raw < last_raw) raw_wrapped = true;
    }
    last_frame = s.frame;
    last_raw = s.frame_raw;
    for (const auto& t : s.tools) missing_records += t.status == trk::ToolStatus::kMissing;
    ++count;
  }
};

}  // namespace cellbench::test
