#include "tracker_command.hpp"

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cellbench/sim_tracker/scripted_trajectory.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"

namespace cellbench::sim {
namespace {

using sim_tracker::SimFault;

struct ScheduledFault {
  double at_s;
  SimFault fault;
};

// KIND[:ARG]@T_S, e.g. flip-crc:3@5 (3 replies at t=5 s), stall:2.5@10, wrap:100@1, truncate@4.
ScheduledFault parse_fault(const std::string& spec) {
  const auto at = spec.find('@');
  if (at == std::string::npos)
    throw CLI::ValidationError("--fault", "expected KIND[:ARG]@T_S: " + spec);
  std::string kind = spec.substr(0, at);
  std::string arg;
  if (const auto colon = kind.find(':'); colon != std::string::npos) {
    arg = kind.substr(colon + 1);
    kind.resize(colon);
  }
  ScheduledFault f{};
  try {
    f.at_s = std::stod(spec.substr(at + 1));
    if (kind == "flip-crc" || kind == "truncate") {
      f.fault.kind = kind == "flip-crc" ? SimFault::Kind::kFlipCrc : SimFault::Kind::kTruncate;
      f.fault.count = arg.empty() ? 1U : static_cast<std::uint32_t>(std::stoul(arg));
    } else if (kind == "stall") {
      f.fault.kind = SimFault::Kind::kStall;
      f.fault.duration_s = arg.empty() ? 1.0 : std::stod(arg);
    } else if (kind == "wrap") {
      f.fault.kind = SimFault::Kind::kFrameWrap;
      f.fault.frames_before_wrap = arg.empty() ? 10U : static_cast<std::uint32_t>(std::stoul(arg));
    } else {
      throw CLI::ValidationError(
          "--fault", "unknown fault kind '" + kind + "' (flip-crc, truncate, stall, wrap)");
    }
  } catch (const std::logic_error&) {
    throw CLI::ValidationError("--fault", "bad number in " + spec);
  }
  return f;
}

sim_tracker::Pose pose_from(const std::vector<double>& v) {
  sim_tracker::Pose p;
  p.p_mm = {v[0], v[1], v[2]};
  if (v.size() == 7) p.q = {v[3], v[4], v[5], v[6]};
  return p;
}

}  // namespace

sim_tracker::SimTrackerConfig make_tracker_config(const TrackerOptions& o) {
  sim_tracker::SimTrackerConfig cfg;
  cfg.seed = o.seed;
  cfg.noise_mm = o.noise_mm;
  cfg.frame_rate_hz = o.rate_hz;
  cfg.latency_ms = o.latency_ms;
  cfg.frame_start = o.frame_start;
  cfg.T_tracker_robot = pose_from(o.base);
  cfg.tools.clear();
  sim_tracker::SimTool robot;
  robot.handle = 0x0A;
  robot.T_tcp_target = pose_from(o.target);
  if (o.occlusion.size() == 2) {
    robot.occlusion_period_s = o.occlusion[0];
    robot.occlusion_duration_s = o.occlusion[1];
  }
  cfg.tools.push_back(robot);
  if (o.reference) {
    sim_tracker::SimTool ref;
    ref.handle = 0x0B;
    ref.on_robot = false;
    ref.T_tracker_target.p_mm = {-300.0, 200.0, -1800.0};
    cfg.tools.push_back(ref);
  }
  for (int i = 0; i < o.strays; ++i) {
    // Alternate inside and outside the volume so the 0x0800 rule is visible.
    cfg.strays_mm.push_back({100.0 * i, -50.0, i % 2 == 0 ? -1500.0 : -200.0});
  }
  return cfg;
}

bool publish_tracker_link(const sim_tracker::TrackerSimServer& server, const TrackerOptions& o,
                          const std::string& program) {
  if (o.pty) {
    if (!o.pty_link.empty()) {
      std::error_code ec;
      std::filesystem::remove(o.pty_link, ec);
      std::filesystem::create_symlink(server.pty_path(), o.pty_link, ec);
      if (ec) {
        std::cerr << program << ": cannot link " << o.pty_link << ": " << ec.message() << "\n";
        return false;
      }
    }
    std::cout << "tracker sim on pty " << server.pty_path() << std::endl;
  } else {
    std::cout << "tracker sim listening on tcp 127.0.0.1:" << server.tcp_port() << std::endl;
  }

  return true;
}

void unpublish_tracker_link(const TrackerOptions& o) {
  if (!o.pty_link.empty()) {
    std::error_code ec;
    std::filesystem::remove(o.pty_link, ec);
  }
}

namespace {

int run_tracker(const TrackerOptions& o) {
  std::vector<ScheduledFault> faults;
  for (const auto& s : o.faults) faults.push_back(parse_fault(s));
  const sim_tracker::SimTrackerConfig cfg = make_tracker_config(o);
  std::shared_ptr<const sim_tracker::TruthSource> truth = sim_tracker::ScriptedTrajectory::circle(
      {o.circle[0], o.circle[1], o.circle[2]}, o.circle[3], o.circle[4]);

  // Block the stop signals before any thread starts, then wait for them synchronously.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  sim_tracker::TrackerSimServer server(
      cfg, truth,
      o.pty ? sim_tracker::TrackerSimServer::Link::kPty : sim_tracker::TrackerSimServer::Link::kTcp,
      o.tcp_port);
  try {
    server.start();
  } catch (const std::exception& e) {
    std::cerr << "cellbench-sim tracker: " << e.what() << "\n";
    return 1;
  }
  if (!publish_tracker_link(server, o, "cellbench-sim tracker")) return 1;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t next_fault = 0;
  std::sort(faults.begin(), faults.end(),
            [](const auto& a, const auto& b) { return a.at_s < b.at_s; });
  for (;;) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    while (next_fault < faults.size() && faults[next_fault].at_s <= t)
      server.inject(faults[next_fault++].fault);
    if (o.duration_s > 0.0 && t >= o.duration_s) break;
    const timespec tick{0, 20'000'000};
    const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) break;
  }
  server.stop();
  unpublish_tracker_link(o);
  const auto c = server.counters();
  std::cout << "tracker sim: " << c.commands << " commands, " << c.tracking_replies
            << " tracking replies, " << c.breaks << " breaks, " << c.errors_sent << " errors sent"
            << std::endl;
  return 0;
}

}  // namespace

void add_tracker_device_options(CLI::App& cmd, TrackerOptions& o) {
  cmd.add_option("--tcp-port", o.tcp_port, "TCP port on 127.0.0.1 (0: ephemeral)")
      ->capture_default_str();
  cmd.add_flag("--pty", o.pty, "Serve on a pseudo-terminal instead of TCP");
  cmd.add_option("--pty-link", o.pty_link, "With --pty: create this symlink to the pty");
  cmd.add_option("--noise-mm", o.noise_mm, "Position noise sigma per axis (mm)")
      ->capture_default_str();
  cmd.add_option("--rate-hz", o.rate_hz, "Frame rate (Hz)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--latency-ms", o.latency_ms, "Reply latency of TX/BX (ms)")
      ->capture_default_str();
  cmd.add_option("--frame-start", o.frame_start, "Frame counter at start")->capture_default_str();
  cmd.add_option("--base", o.base, "T_tracker_robot: x,y,z[,qw,qx,qy,qz] (mm)")
      ->delimiter(',')
      ->expected(3, 7);
  cmd.add_option("--target", o.target, "Target offset on the TCP: x,y,z (mm)")
      ->delimiter(',')
      ->expected(3);
  cmd.add_flag("--reference", o.reference, "Add a static reference tool, handle 0B");
  cmd.add_option("--occlusion", o.occlusion, "Occlude the robot target: period_s,duration_s")
      ->delimiter(',')
      ->expected(2);
  cmd.add_option("--strays", o.strays, "Passive stray markers (every second one out of volume)");
}

void add_tracker_command(CLI::App& app, int& status) {
  auto o = std::make_shared<TrackerOptions>();
  CLI::App* cmd =
      app.add_subcommand("tracker", "Simulated NDI tracker (Combined API TX/BX) over TCP or a pty");
  add_tracker_device_options(*cmd, *o);
  cmd->add_option("--seed", o->seed, "Noise seed")->capture_default_str();
  cmd->add_option("--circle", o->circle, "TCP circle in robot base: cx,cy,cz,radius_mm,period_s")
      ->delimiter(',')
      ->expected(5);
  cmd->add_option("--fault", o->faults,
                  "KIND[:ARG]@T_S: flip-crc:N, truncate:N, stall:SECONDS, wrap:FRAMES");
  cmd->add_option("--duration-s", o->duration_s,
                  "Exit after this many seconds (0: run until SIGINT/SIGTERM)");
  cmd->callback([o, &status] {
    for (const auto& f : o->faults) parse_fault(f);  // usage errors before anything starts
    status = run_tracker(*o);
  });
}

}  // namespace cellbench::sim
