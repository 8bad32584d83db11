#include "cellbench/cell/sim_cell_host.hpp"

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/sim_cell/krc_truth_adapter.hpp"
#include "cellbench/sim_krc/rsi_ethernet_config.hpp"

namespace cellbench::cell {
namespace {

using Steady = std::chrono::steady_clock;

/// Where static (non-robot) tracker tools sit, tracker frame (mm): the first one here, each
/// further one 100 mm along x.
constexpr std::array<double, 3> kReferenceToolMm{-600.0, 300.0, -1900.0};

std::uint8_t parse_handle(const std::string& hex) {
  return static_cast<std::uint8_t>(std::stoul(hex, nullptr, 16));
}

}  // namespace

SimCellSettings SimCellSettings::from_config(const daemon::Config& c, std::uint16_t rsi_port) {
  SimCellSettings s;
  s.krc_enabled = c.sim.krc.enabled;
  s.tracker_enabled = c.sim.tracker.enabled;

  auto& k = s.krc;
  k.time_scale = c.sim.time_scale;
  k.rsi_enabled = true;
  k.rsi.ethernet = sim_krc::RsiEthernetConfig::cellbench_default();
  k.rsi.ethernet.ip_number = "127.0.0.1";
  k.rsi.ethernet.port = rsi_port;
  k.rsi.ethernet.sentype = c.robot.rsi.sentype;
  k.rsi.cycle_ms = c.robot.rsi.cycle_ms;
  k.rsi.timeout_cycles = c.sim.krc.rsi_timeout_cycles;
  k.eki_enabled = true;
  k.eki_bind = "127.0.0.1";
  k.eki_port = static_cast<std::uint16_t>(c.robot.eki.port);
  const auto& im = c.sim.krc.imperfections;
  k.imperfections.seed = c.sim.krc.seed;
  k.imperfections.enabled = im.enabled;
  k.imperfections.joint_offset_sigma_deg = im.joint_offset_sigma_deg;
  k.imperfections.link_length_sigma_mm = im.link_length_sigma_mm;
  k.imperfections.repeatability_sigma_deg = im.repeatability_sigma_deg;
  k.imperfections.backlash_deg = im.backlash_deg;
  k.imperfections.servo_natural_hz = im.servo_natural_hz;
  k.imperfections.servo_damping = im.servo_damping;
  k.imperfections.path_lag_s = im.path_lag_s;
  k.imperfections.velocity_ripple = im.velocity_ripple;
  k.imperfections.ripple_hz = im.ripple_hz;
  k.tool1 = kuka::KukaPose{};  // TOOL_DATA[1] = identity: RIst is the flange pose

  for (std::size_t i = 0; i < 3; ++i) {
    s.p_flange_marker_mm[i] = c.tool.p_flange_tool_mm[i] + c.sim.truth.marker_offset_error_mm[i];
  }
  auto& t = s.tracker;
  t.seed = c.sim.tracker.seed;
  t.noise_mm = c.sim.tracker.noise_mm;
  t.rms_mm = c.sim.tracker.rms_mm;
  t.latency_ms = c.sim.tracker.latency_ms;
  t.frame_rate_hz = c.tracker.frame_rate_hz;
  t.T_tracker_robot.q = c.sim.truth.q_tracker_robot;
  t.T_tracker_robot.p_mm = c.sim.truth.t_tracker_robot_mm;
  t.volume.min_mm = c.sim.tracker.volume_min_mm;
  t.volume.max_mm = c.sim.tracker.volume_max_mm;
  t.tools.clear();
  int static_index = 0;
  for (const auto& tool : c.tracker.tools) {
    sim_tracker::SimTool st;
    st.handle = parse_handle(tool.port_handle);
    if (tool.name == c.tool.tracker_tool) {
      st.on_robot = true;
      st.T_tcp_target.p_mm = s.p_flange_marker_mm;
    } else {
      st.on_robot = false;
      st.T_tracker_target.p_mm = kReferenceToolMm;
      st.T_tracker_target.p_mm[0] += 100.0 * static_index++;
    }
    t.tools.push_back(st);
  }
  s.tracker_tcp_port = static_cast<std::uint16_t>(c.tracker.port);
  return s;
}

struct SimCellHost::Impl {
  std::shared_ptr<sim_krc::SimKrc> krc;
  std::shared_ptr<sim_cell::KrcTruthAdapter> adapter;
  std::unique_ptr<sim_tracker::TrackerSimServer> tracker;
  std::thread watchdog;
  std::mutex mutex;
  std::condition_variable cv;
  bool stop_requested = false;
  std::atomic<std::uint64_t> rsi_restarts{0};
  SimRsiSnapshot rsi_snapshot;  // guarded by mutex
  Eigen::Vector3d p_flange_marker = Eigen::Vector3d::Zero();
};

SimCellHost::SimCellHost(SimCellSettings settings)
    : settings_(std::move(settings)), impl_(std::make_unique<Impl>()) {
  if (settings_.tracker_enabled && !settings_.krc_enabled) {
    throw std::invalid_argument("SimCellHost: the simulated tracker needs the simulated KRC");
  }
  impl_->p_flange_marker =
      Eigen::Vector3d(settings_.p_flange_marker_mm[0], settings_.p_flange_marker_mm[1],
                      settings_.p_flange_marker_mm[2]);
}

SimCellHost::~SimCellHost() { stop(); }

void SimCellHost::start() {
  Impl& m = *impl_;
  if (!settings_.krc_enabled || m.krc) return;
  m.krc = std::make_shared<sim_krc::SimKrc>(settings_.krc);
  m.krc->start();
  if (settings_.tracker_enabled) {
    m.adapter = std::make_shared<sim_cell::KrcTruthAdapter>(m.krc);
    m.tracker = std::make_unique<sim_tracker::TrackerSimServer>(
        settings_.tracker, m.adapter, sim_tracker::TrackerSimServer::Link::kTcp,
        settings_.tracker_tcp_port, m.adapter->clock());
    try {
      m.tracker->start();
    } catch (...) {
      m.tracker.reset();
      m.krc->stop();
      m.krc.reset();
      throw;
    }
  }
  {
    const std::lock_guard lock(m.mutex);
    m.stop_requested = false;
  }
  // The watchdog owns the KRC's RSI sender (a restart replaces it): it restarts RSI after a
  // timeout (as an operator acknowledging KSS29002 would) and publishes a snapshot of it.
  const bool restart = settings_.rsi_restart;
  m.watchdog = std::thread([&m, restart] {
    std::unique_lock lock(m.mutex);
    while (!m.stop_requested) {
      lock.unlock();
      SimRsiSnapshot snap;
      bool restarted = false;
      if (auto* rsi = m.krc->rsi()) {
        const auto st = rsi->state();
        snap.state = std::string(sim_krc::to_string(st));
        snap.message = rsi->message();
        const auto c = rsi->counters();
        snap.sent = c.sent;
        snap.late = c.late;
        if (restart && (st == sim_krc::RsiSenderState::kTimeout ||
                        st == sim_krc::RsiSenderState::kStoppedByStop)) {
          m.krc->restart_rsi();
          restarted = true;
        }
      } else {
        snap.state = "disabled";
      }
      lock.lock();
      m.rsi_snapshot = std::move(snap);
      if (restarted) ++m.rsi_restarts;
      m.cv.wait_for(lock, std::chrono::milliseconds(20), [&m] { return m.stop_requested; });
    }
  });
}

void SimCellHost::stop() {
  Impl& m = *impl_;
  {
    const std::lock_guard lock(m.mutex);
    m.stop_requested = true;
  }
  m.cv.notify_all();
  if (m.watchdog.joinable()) m.watchdog.join();
  if (m.tracker) m.tracker->stop();  // first: its I/O thread reads the KRC's truth
  if (m.krc) m.krc->stop();
}

std::uint16_t SimCellHost::eki_port() const { return impl_->krc ? impl_->krc->eki_port() : 0; }

std::uint16_t SimCellHost::tracker_port() const {
  return impl_->tracker ? impl_->tracker->tcp_port() : 0;
}

double SimCellHost::to_sim_s(std::int64_t t_host_us) const {
  if (!impl_->krc) throw std::logic_error("SimCellHost: no simulated KRC running");
  const Steady::time_point tp(
      std::chrono::duration_cast<Steady::duration>(std::chrono::microseconds(t_host_us)));
  return impl_->krc->clock().to_sim_s(tp);
}

std::optional<SimTruthAt> SimCellHost::truth_at_host(std::int64_t t_host_us,
                                                     double max_wait_s) const {
  if (!impl_->krc) return std::nullopt;
  const double t_sim = to_sim_s(t_host_us);
  auto s = impl_->krc->truth_at(t_sim);
  if (!s && t_sim <= impl_->krc->now_s() && t_sim > impl_->krc->now_s() - 1.0) {
    const auto deadline = Steady::now() + std::chrono::duration_cast<Steady::duration>(
                                              std::chrono::duration<double>(max_wait_s));
    while (!s && Steady::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      s = impl_->krc->truth_at(t_sim);
    }
  }
  if (!s) return std::nullopt;
  SimTruthAt out;
  out.t_host_us = t_host_us;
  out.t_sim_s = t_sim;
  out.flange = s->T_robot_flange;
  const Eigen::Isometry3d T =
      calib::pose_from_kuka_xyzabc(out.flange.x_mm, out.flange.y_mm, out.flange.z_mm,
                                   out.flange.a_deg, out.flange.b_deg, out.flange.c_deg);
  const Eigen::Vector3d p = T * impl_->p_flange_marker;
  out.p_marker_robot_mm = {p.x(), p.y(), p.z()};
  return out;
}

const sim_krc::GroundTruth& SimCellHost::ground_truth() const {
  if (!impl_->krc) throw std::logic_error("SimCellHost: no simulated KRC running");
  return impl_->krc->ground_truth();
}

void SimCellHost::inject_tracker(const sim_tracker::SimFault& fault) {
  if (!impl_->tracker) throw std::logic_error("SimCellHost: no simulated tracker running");
  impl_->tracker->inject(fault);
}

void SimCellHost::drop_eki() {
  if (!impl_->krc) throw std::logic_error("SimCellHost: no simulated KRC running");
  impl_->krc->drop_eki_client();
}

std::uint64_t SimCellHost::rsi_restarts() const { return impl_->rsi_restarts.load(); }

SimRsiSnapshot SimCellHost::rsi_snapshot() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->rsi_snapshot;
}
sim_krc::SimKrc* SimCellHost::krc() { return impl_->krc.get(); }
sim_tracker::TrackerSimServer* SimCellHost::tracker() { return impl_->tracker.get(); }

}  // namespace cellbench::cell
