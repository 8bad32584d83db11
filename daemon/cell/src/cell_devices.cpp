#include "cellbench/cell/cell_devices.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <utility>

#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/rpc_error.hpp"
#include "cellbench/daemon/run_manager.hpp"
#include "cellbench/daemon/storage.hpp"

namespace cellbench::cell {
namespace {

using nlohmann::json;
using Steady = std::chrono::steady_clock;
using daemon::RpcError;
namespace rpc_code = daemon::rpc_code;

constexpr auto kRunPollPeriod = std::chrono::milliseconds(20);
constexpr auto kSamplesPeriod = std::chrono::milliseconds(100);  // `samples` at 10 Hz
constexpr std::size_t kMaxTruthTimes = 100000;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Steady::now().time_since_epoch())
      .count();
}

json pose_json(const kuka::KukaPose& p) { return json(p.as_array()); }

json robot_observation_json(const daemon::RobotObservation& o) {
  return json{{"t_host_us", o.t_host_us},
              {"ipoc", o.ipoc},
              {"pose_robot", o.pose_robot},
              {"pose_cmd_robot", o.pose_cmd_robot},
              {"joints_deg", o.joints_deg}};
}

json tracker_observation_json(const daemon::TrackerObservation& o) {
  return json{{"t_host_us", o.t_host_us},
              {"frame", o.frame},
              {"visible", o.visible},
              {"p_tracker_mm", o.p_tracker_mm},
              {"q_tracker_tool", o.q_tracker_tool},
              {"rms_mm", o.rms_mm}};
}

/// Strict reader of the sim.* method params (the core's RpcParams is private to the daemon).
class Params {
 public:
  Params(const json& p, std::initializer_list<const char*> allowed) : p_(p) {
    if (!p_.is_object()) throw invalid("params must be an object");
    for (const auto& [key, value] : p_.items()) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) throw invalid("unknown parameter '" + key + "'");
    }
  }
  static RpcError invalid(const std::string& what) {
    return RpcError(rpc_code::kInvalidParams, "Invalid params: " + what);
  }
  std::optional<std::string> string(const char* key, bool required) const {
    if (!p_.contains(key)) {
      if (required) throw invalid(std::string("missing '") + key + "'");
      return std::nullopt;
    }
    if (!p_[key].is_string()) throw invalid(std::string("'") + key + "' must be a string");
    return p_[key].get<std::string>();
  }
  std::optional<double> number(const char* key, double lo, double hi) const {
    if (!p_.contains(key)) return std::nullopt;
    const json& v = p_[key];
    if (!v.is_number() || !(v.get<double>() > lo) || !(v.get<double>() <= hi)) {
      throw invalid(std::string("'") + key + "' must be a number in (" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
    }
    return v.get<double>();
  }
  std::optional<std::int64_t> integer(const char* key, std::int64_t lo, std::int64_t hi) const {
    if (!p_.contains(key)) return std::nullopt;
    const json& v = p_[key];
    if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi) {
      throw invalid(std::string("'") + key + "' must be an integer in " + std::to_string(lo) +
                    ".." + std::to_string(hi));
    }
    return v.get<std::int64_t>();
  }
  const json* get(const char* key) const { return p_.contains(key) ? &p_[key] : nullptr; }

 private:
  const json& p_;
};

}  // namespace

class CellDevices::Impl {
 public:
  explicit Impl(daemon::Daemon& d)
      : daemon_(d),
        config_(d.config()),
        log_(d.logger()),
        robot_(RsiRobotPortOptions::from_config(config_)),
        tracker_(NdiTrackerPortOptions::from_config(config_)),
        shared_(std::make_shared<Shared>()) {
    robot_.set_sink([this](const daemon::RobotObservation& o) { record(o); });
    tracker_.set_sink([this](const TrackerFrameRecord& r) { record(r); });
    daemon_.add_status_section("robot", [this] { return robot_status(); });
    daemon_.add_status_section("tracker", [this] { return tracker_status(); });
    daemon_.add_status_section("sim", [this] { return sim_status(); });
    if (config_.sim.krc.enabled || config_.sim.tracker.enabled) register_sim_methods();
  }

  ~Impl() { stop(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void start() {
    if (started_) return;
    started_ = true;
    robot_.start_rsi();
    std::uint16_t eki_port = 0;
    std::uint16_t tracker_port = 0;
    if (config_.sim.krc.enabled || config_.sim.tracker.enabled) {
      auto host =
          std::make_shared<SimCellHost>(SimCellSettings::from_config(config_, robot_.rsi_port()));
      host->start();
      eki_port = host->eki_port();
      tracker_port = host->tracker_port();
      const std::lock_guard lock(sim_mutex_);
      sim_ = std::move(host);
    }
    robot_.start_eki(eki_port);
    tracker_.start(tracker_port);
    ticker_ = std::thread([this] { tick(); });
    log_->info("cell: RSI on {}:{}, EKI {}:{}, tracker {}{}", robot_.options().rsi.bind_host,
               robot_.rsi_port(), robot_.options().eki.host,
               eki_port != 0 ? eki_port : robot_.options().eki.port,
               config_.tracker.link == "tcp"
                   ? config_.tracker.host + ":" +
                         std::to_string(tracker_port != 0 ? tracker_port : config_.tracker.port)
                   : config_.tracker.device,
               sim_ ? " (simulated cell, time scale " + std::to_string(config_.sim.time_scale) + ")"
                    : std::string());
  }

  void stop() {
    {
      const std::lock_guard lock(tick_mutex_);
      tick_stop_ = true;
    }
    tick_cv_.notify_all();
    if (ticker_.joinable()) ticker_.join();
    robot_.shutdown();
    tracker_.shutdown();
    std::shared_ptr<SimCellHost> host;
    {
      const std::lock_guard lock(sim_mutex_);
      host = sim_;
    }
    if (host) host->stop();
  }

  daemon::Daemon& daemon_;
  const daemon::Config& config_;
  std::shared_ptr<spdlog::logger> log_;
  RsiRobotPort robot_;
  NdiTrackerPort tracker_;

  /// Shared with the lambdas posted to the io thread (they may outlive this object).
  struct Shared {
    std::atomic<std::int64_t> run_id{0};
    std::atomic<bool> poll_pending{false};
    std::atomic<bool> io_running{false};
  };
  std::shared_ptr<Shared> shared_;

  mutable std::mutex sim_mutex_;
  std::shared_ptr<SimCellHost> sim_;
  bool started_ = false;

  std::thread ticker_;
  std::mutex tick_mutex_;
  std::condition_variable tick_cv_;
  bool tick_stop_ = false;

  std::atomic<std::uint64_t> recorded_robot_{0};
  std::atomic<std::uint64_t> recorded_tracker_{0};
  std::atomic<std::uint64_t> refused_{0};

  std::shared_ptr<SimCellHost> sim() const {
    const std::lock_guard lock(sim_mutex_);
    return sim_;
  }

  void record(const daemon::RobotObservation& o) {
    const std::int64_t run = shared_->run_id.load(std::memory_order_relaxed);
    if (run == 0) return;
    daemon::RobotSample s;
    s.run_id = run;
    s.t_host_us = o.t_host_us;
    s.ipoc = static_cast<std::uint32_t>(o.ipoc);
    s.pose_robot = o.pose_robot;
    s.joints_deg = o.joints_deg;
    if (daemon_.storage().enqueue(s)) {
      ++recorded_robot_;
    } else {
      ++refused_;
    }
  }

  void record(const TrackerFrameRecord& r) {
    const std::int64_t run = shared_->run_id.load(std::memory_order_relaxed);
    if (run == 0) return;
    daemon::TrackerSample s;
    s.run_id = run;
    s.t_host_us = r.observation.t_host_us;
    s.t_device_us = r.t_device_us;
    s.frame = r.frame_raw;
    s.port_handle = r.port_handle;
    s.visible = r.observation.visible;
    s.p_tracker_mm = r.observation.p_tracker_mm;
    s.q_tracker_tool = r.observation.q_tracker_tool;
    s.rms_error_mm = r.observation.rms_mm;
    s.status = r.port_status;
    if (daemon_.storage().enqueue(s)) {
      ++recorded_tracker_;
    } else {
      ++refused_;
    }
  }

  /// Ticker thread: polls the active run on the io thread (RunManager is io-thread only) and
  /// publishes `samples`.
  void tick() {
    auto last_samples = Steady::now();
    daemon::RunManager* runs = &daemon_.runs();
    for (;;) {
      {
        std::unique_lock lock(tick_mutex_);
        if (tick_cv_.wait_for(lock, kRunPollPeriod, [&] { return tick_stop_; })) break;
      }
      if (!shared_->poll_pending.exchange(true)) {
        daemon_.post([shared = shared_, runs] {
          const auto cur = runs->current();
          shared->run_id.store(runs->active() && cur ? cur->id : 0);
          shared->io_running.store(true);
          shared->poll_pending.store(false);
        });
      }
      // At least kSamplesPeriod between two notifications (never a catch-up burst).
      const auto t = Steady::now();
      if (t - last_samples >= kSamplesPeriod) {
        last_samples = t;
        const auto t_us =
            std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
        // Only once the io thread runs: the control server exists from then on.
        if (shared_->io_running.load()) daemon_.publish("samples", samples_json(t_us));
      }
    }
  }

  json samples_json(std::int64_t t_host_us) const {
    json tools = json::object();
    for (const auto& t : tracker_.options().tools) {
      const auto o = tracker_.latest(t.name);
      tools[t.name] = o ? tracker_observation_json(*o) : json(nullptr);
    }
    const auto r = robot_.latest();
    const std::int64_t run = shared_->run_id.load();
    return json{{"t_host_us", t_host_us},
                {"run_id", run != 0 ? json(run) : json(nullptr)},
                {"robot", r ? robot_observation_json(*r) : json(nullptr)},
                {"robot_connected", robot_.connected()},
                {"tracker", tools},
                {"tracker_connected", tracker_.connected()},
                {"recorded",
                 json{{"robot", recorded_robot_.load()}, {"tracker", recorded_tracker_.load()}}}};
  }

  json robot_status() const {
    const auto s = robot_.stats();
    const auto r = robot_.latest();
    const auto& o = robot_.options();
    return json{{"connected", robot_.connected()},
                {"problem", robot_.problem()},
                {"rsi", json{{"bind", o.rsi.bind_host},
                             {"port", robot_.rsi_port()},
                             {"cycles", s.rsi.cycles},
                             {"late", s.rsi.late},
                             {"malformed", s.rsi.malformed},
                             {"ring_overflow", s.rsi.ring_overflow},
                             {"send_errors", s.rsi.send_errors},
                             {"last_delay", s.rsi.last_delay},
                             {"period_mean_us", s.rsi.period_mean_us},
                             {"restarts", s.rsi_restarts}}},
                {"eki", json{{"host", o.eki.host},
                             {"connected", robot_.eki_connected()},
                             {"connects", s.eki_connects},
                             {"tool", o.tool},
                             {"base", o.base}}},
                {"latest", r ? robot_observation_json(*r) : json(nullptr)},
                {"counters", json{{"states", s.states},
                                  {"moves_sent", s.moves_sent},
                                  {"moves_reached", s.moves_reached},
                                  {"moves_failed", s.moves_failed},
                                  {"moves_stopped", s.moves_stopped},
                                  {"moves_link_lost", s.moves_link_lost},
                                  {"stops", s.stops},
                                  {"link_losses", s.link_losses}}},
                {"recorded_samples", recorded_robot_.load()},
                {"recording_refused", refused_.load()}};
  }

  json tracker_status() const {
    const auto s = tracker_.stats();
    json tools = json::object();
    for (const auto& t : tracker_.options().tools) {
      const auto o = tracker_.latest(t.name);
      tools[t.name] = o ? tracker_observation_json(*o) : json(nullptr);
    }
    return json{{"connected", tracker_.connected()},
                {"problem", tracker_.problem()},
                {"state", s.state},
                {"last_error", s.last_error},
                {"sessions", s.sessions},
                {"frame_rate_hz", tracker_.frame_rate_hz()},
                {"tools", tools},
                {"counters", json{{"frames", s.frames},
                                  {"records", s.records},
                                  {"visible", s.visible},
                                  {"not_visible", s.not_visible},
                                  {"unknown_handles", s.unknown_handles},
                                  {"link_losses", s.link_losses},
                                  {"replies", s.link.replies},
                                  {"crc_errors", s.link.crc_errors},
                                  {"timeouts", s.link.timeouts},
                                  {"garbage", s.link.garbage},
                                  {"device_errors", s.link.device_errors},
                                  {"frame_gaps", s.link.frame_gaps},
                                  {"reconnects", s.link.reconnects},
                                  {"queue_overflows", s.link.queue_overflows}}},
                {"recorded_samples", recorded_tracker_.load()}};
  }

  json sim_status() const {
    const auto host = sim();
    json out{{"krc", json{{"enabled", config_.sim.krc.enabled}}},
             {"tracker", json{{"enabled", config_.sim.tracker.enabled}}},
             {"time_scale", config_.sim.time_scale}};
    if (!host) return out;
    if (auto* krc = host->krc()) {
      auto& k = out["krc"];
      k["eki_port"] = host->eki_port();
      k["t_sim_s"] = krc->now_s();
      k["rsi_restarts"] = host->rsi_restarts();
      const auto rsi = host->rsi_snapshot();
      k["rsi_state"] = rsi.state;
      k["rsi_message"] = rsi.message;
      k["rsi_sent"] = rsi.sent;
      k["rsi_late"] = rsi.late;
    }
    if (auto* tr = host->tracker()) {
      const auto c = tr->counters();
      auto& t = out["tracker"];
      t["tcp_port"] = host->tracker_port();
      t["commands"] = c.commands;
      t["tracking_replies"] = c.tracking_replies;
      t["crc_flipped"] = c.crc_flipped;
      t["stalls"] = c.stalls;
      t["connections"] = c.connections;
    }
    return out;
  }

  std::shared_ptr<SimCellHost> require_sim() const {
    auto host = sim();
    if (!host || !host->krc()) {
      throw RpcError(rpc_code::kInternalError, "the simulated cell is not running");
    }
    return host;
  }

  json truth_json(const json& params) const {
    Params p(params, {"at_host_us"});
    std::vector<std::int64_t> times;
    if (const json* at = p.get("at_host_us")) {
      if (!at->is_array()) throw Params::invalid("'at_host_us' must be an array of integers");
      if (at->size() > kMaxTruthTimes) {
        throw Params::invalid("'at_host_us' has more than " + std::to_string(kMaxTruthTimes) +
                              " times");
      }
      for (const auto& t : *at) {
        if (!t.is_number_integer()) {
          throw Params::invalid("'at_host_us' must be an array of integers");
        }
        times.push_back(t.get<std::int64_t>());
      }
    }
    const auto host = require_sim();
    const auto& settings = host->settings();
    const auto& gt = host->ground_truth();
    const auto& im = gt.config;
    const std::int64_t t_now = now_us();
    // SimClock: t_sim = (t_host - epoch) * time_scale; epoch = the host time of t_sim = 0.
    const auto epoch = std::chrono::duration_cast<std::chrono::microseconds>(
                           host->krc()->clock().to_steady(0.0).time_since_epoch())
                           .count();
    json at = json::array();
    for (const std::int64_t t : times) {
      const auto s = host->truth_at_host(t);
      if (s) {
        at.push_back(json{{"t_host_us", t},
                          {"t_sim_s", s->t_sim_s},
                          {"flange", pose_json(s->flange)},
                          {"p_marker_robot_mm", s->p_marker_robot_mm}});
      } else {
        at.push_back(json{{"t_host_us", t},
                          {"t_sim_s", host->to_sim_s(t)},
                          {"flange", nullptr},
                          {"p_marker_robot_mm", nullptr},
                          {"error", "outside the simulated KRC's truth history"}});
      }
    }
    std::array<double, 3> offset_error{};
    for (std::size_t i = 0; i < 3; ++i) {
      offset_error[i] = settings.p_flange_marker_mm[i] - config_.tool.p_flange_tool_mm[i];
    }
    return json{{"T_tracker_robot", json{{"q", settings.tracker.T_tracker_robot.q},
                                         {"t_mm", settings.tracker.T_tracker_robot.p_mm}}},
                {"p_flange_marker_mm", settings.p_flange_marker_mm},
                {"p_flange_tool_nominal_mm", config_.tool.p_flange_tool_mm},
                {"marker_offset_error_mm", offset_error},
                {"time_scale", host->time_scale()},
                {"sim_epoch_host_us", epoch},
                {"t_host_us_now", t_now},
                {"t_sim_s_now", host->to_sim_s(t_now)},
                {"tracker_enabled", host->tracker_enabled()},
                {"tracker_noise_mm", settings.tracker.noise_mm},
                {"imperfections", json{{"enabled", im.enabled},
                                       {"seed", im.seed},
                                       {"joint_offset_sigma_deg", im.joint_offset_sigma_deg},
                                       {"link_length_sigma_mm", im.link_length_sigma_mm},
                                       {"repeatability_sigma_deg", im.repeatability_sigma_deg},
                                       {"backlash_deg", im.backlash_deg},
                                       {"servo_natural_hz", im.servo_natural_hz},
                                       {"servo_damping", im.servo_damping},
                                       {"path_lag_s", im.path_lag_s},
                                       {"velocity_ripple", im.velocity_ripple},
                                       {"ripple_hz", im.ripple_hz}}},
                {"joint_offsets_deg", gt.joint_offsets_deg},
                {"at", at}};
  }

  json fault(const json& params) {
    Params p(params, {"device", "kind", "duration_s", "count"});
    const std::string device = *p.string("device", true);
    const std::string kind = *p.string("kind", true);
    const auto duration = p.number("duration_s", 0.0, 600.0);
    const auto count = p.integer("count", 1, 100000);
    const auto host = require_sim();
    json out{{"device", device}, {"kind", kind}, {"injected", true}};
    if (device == "tracker") {
      if (!host->tracker())
        throw RpcError(rpc_code::kInvalidParams, "Invalid params: the tracker is not simulated");
      sim_tracker::SimFault f;
      if (kind == "stall") {
        f.kind = sim_tracker::SimFault::Kind::kStall;
        f.duration_s = duration.value_or(2.0);
        if (count) throw Params::invalid("'count' is not a parameter of a tracker stall");
        out["duration_s"] = f.duration_s;
      } else if (kind == "crc") {
        f.kind = sim_tracker::SimFault::Kind::kFlipCrc;
        f.count = static_cast<std::uint32_t>(count.value_or(1));
        if (duration)
          throw Params::invalid("'duration_s' is not a parameter of a tracker crc fault");
        out["count"] = f.count;
      } else {
        throw Params::invalid("tracker faults are stall or crc, not '" + kind + "'");
      }
      host->inject_tracker(f);
    } else if (device == "eki") {
      if (kind != "drop") throw Params::invalid("the eki fault is drop, not '" + kind + "'");
      if (duration || count) throw Params::invalid("an eki drop takes no duration_s or count");
      host->drop_eki();
    } else if (device == "rsi") {
      if (kind != "stop") throw Params::invalid("the rsi fault is stop, not '" + kind + "'");
      if (count) throw Params::invalid("an rsi stop takes no count");
      const double d = duration.value_or(1.0);
      robot_.pause_rsi(d);
      out["duration_s"] = d;
    } else if (device == "storage") {
      if (kind != "full") throw Params::invalid("the storage fault is full, not '" + kind + "'");
      if (count) throw Params::invalid("a storage fault takes no count");
      const double d = duration.value_or(2.0);
      daemon_.storage().simulate_full(
          std::chrono::milliseconds(static_cast<std::int64_t>(std::ceil(d * 1000.0))));
      out["duration_s"] = d;
    } else {
      throw Params::invalid("device must be tracker, eki, rsi or storage, not '" + device + "'");
    }
    log_->warn("sim.fault: {} {}{}", device, kind,
               out.contains("duration_s") ? " for " + out["duration_s"].dump() + " s"
               : out.contains("count")    ? " x" + out["count"].dump()
                                          : std::string());
    return out;
  }

  void register_sim_methods() {
    daemon_.methods().add(
        "sim.truth", [this](const json& params, daemon::RpcSession&) { return truth_json(params); },
        "simulated cell ground truth, and the true flange/marker at host times {at_host_us?}");
    daemon_.methods().add(
        "sim.fault", [this](const json& params, daemon::RpcSession&) { return fault(params); },
        "inject a fault {device: tracker|eki|rsi|storage, kind: stall|crc|drop|stop|full, "
        "duration_s?, count?}");
  }
};

CellDevices::CellDevices(daemon::Daemon& daemon) : impl_(std::make_unique<Impl>(daemon)) {}
CellDevices::~CellDevices() = default;
void CellDevices::start() { impl_->start(); }
void CellDevices::stop() { impl_->stop(); }
daemon::RobotPort& CellDevices::robot() { return impl_->robot_; }
daemon::TrackerPort& CellDevices::tracker() { return impl_->tracker_; }
RsiRobotPort& CellDevices::rsi_robot() { return impl_->robot_; }
NdiTrackerPort& CellDevices::ndi_tracker() { return impl_->tracker_; }
SimCellHost* CellDevices::sim() { return impl_->sim().get(); }
double CellDevices::time_scale() const {
  return impl_->config_.sim.krc.enabled ? impl_->config_.sim.time_scale : 1.0;
}
RecordingStats CellDevices::recording() const {
  RecordingStats r;
  r.run_id = impl_->shared_->run_id.load();
  r.robot_samples = impl_->recorded_robot_.load();
  r.tracker_samples = impl_->recorded_tracker_.load();
  r.refused = impl_->refused_.load();
  return r;
}

}  // namespace cellbench::cell
