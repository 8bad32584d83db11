#include "cellbench/orchestrator/run_orchestrator.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/calibration_pose_set.hpp"
#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/daemon/calibration_solver.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/iso9283_json.hpp"
#include "cellbench/daemon/latency_estimator.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/online_calibration_monitor.hpp"
#include "cellbench/daemon/path_metrics.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/rpc_error.hpp"
#include "cellbench/daemon/run_manager.hpp"
#include "cellbench/daemon/storage.hpp"
#include "cellbench/daemon/tracker_port.hpp"
#include "cellbench/daemon/validation_report.hpp"
#include "cellbench/iso9283/command_path.hpp"
#include "cellbench/iso9283/iso9283_error.hpp"
#include "cellbench/iso9283/program_builder.hpp"
#include "cellbench/iso9283/settling_characteristics.hpp"
#include "cellbench/iso9283/test_cube.hpp"
#include "cellbench/kuka/eki_client.hpp"
#include "rpc_params.hpp"
#include "stream_math.hpp"

namespace cellbench::orchestrator {
namespace {

using daemon::RunEvent;
using daemon::RunState;
using nlohmann::json;
namespace iso = cellbench::iso9283;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

const std::vector<std::string> kTests{"pose", "multidirectional", "distance", "stabilisation",
                                      "path", "corner",           "velocity", "posing_time",
                                      "drift"};

/// Unwinds the worker: the run is paused (wait for resume, then redo the step).
struct PauseSignal {};
/// Unwinds the worker: the run has ended (abort or fail from anywhere) or the daemon stops.
struct EndSignal {};
/// Unwinds the worker: a link is down or the robot stopped; the run is paused with `reason`.
struct LinkLost {
  std::string reason;
  bool auto_resume = true;  ///< resume by itself when the links are back (run.auto_resume)
};
/// The run cannot continue: it fails with this message.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JobType { kCalibrate, kValidate, kTest };

struct Job {
  std::int64_t run_id = 0;
  JobType type = JobType::kTest;
  std::string name;  ///< base|tool|joint|validate, or the test name
  std::string kind;  ///< run kind: "calibrate.base", "test.pose", ...
  int poses = 0;
  bool robust = false;
  unsigned seed = 1;
  int cycles = 0;  ///< 0 = the program's default
  double velocity_percent = 100.0;
  double duration_s = 0.0;
  double load_percent = 100.0;
  int warm_up_cycles = 0;
  std::optional<daemon::CellCalibration> calibration;  ///< the one the run measures with
};

/// One motion of a run: move to `target_mp` (measuring point, base frame) and maybe measure.
struct Step {
  std::string label;
  int index = 0;  ///< position in its cycle (0-based)
  int cycle = 0;  ///< 1-based for ISO cycles, 0 for setup, warm-up and calibration poses
  iso::MotionType type = iso::MotionType::kPtp;
  Eigen::Vector3d target_mp = Eigen::Vector3d::Zero();
  Eigen::Vector3d abc_deg = Eigen::Vector3d::Zero();
  double velocity_percent = 100.0;
  std::optional<double> velocity_mm_s;
  double blend_mm = 0.0;
  double dwell_s = 0.0;
  bool measure = false;
  bool record_path = false;
  std::string direction;
};

/// What one step did.
struct StepRecord {
  std::int64_t t_start_us = 0;
  std::int64_t t_arrived_us = 0;
  std::int64_t t_end_us = 0;
  std::optional<daemon::StationaryMeasurement> measurement;
};

struct MoveSlot {
  std::atomic<bool> done{false};
  std::mutex m;
  daemon::MoveOutcome outcome;
};

int plane_number(const std::string& name) {
  static const std::vector<std::string> kPlanes{"C1-C2-C7-C8", "C2-C3-C8-C5", "C3-C4-C5-C6",
                                                "C4-C1-C6-C7"};
  for (std::size_t i = 0; i < kPlanes.size(); ++i) {
    if (kPlanes[i] == name) return static_cast<int>(i) + 1;
  }
  return 1;
}

json arr(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json nullable(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

constexpr const char* kPositionOnly =
    "single tracker marker: position characteristics only (orientation is not measured)";

}  // namespace

class RunOrchestrator::Impl : public daemon::RunDriver,
                              public std::enable_shared_from_this<RunOrchestrator::Impl> {
 public:
  Impl(daemon::Daemon& d, daemon::RobotPort& robot, daemon::TrackerPort& tracker,
       OrchestratorOptions options)
      : d_(d), robot_(robot), tracker_(tracker), o_(std::move(options)), log_(d.logger()) {
    if (!(o_.time_scale > 0.0)) throw std::invalid_argument("RunOrchestrator: time_scale <= 0");
    if (!log_) log_ = spdlog::default_logger();
    if (const auto rec = d_.storage().latest_calibration()) {
      try {
        auto c = daemon::CellCalibration::from_json(json::parse(rec->result_json));
        c.id = rec->id;
        cal_ = c;
        log_->info("orchestrator: current calibration {} ({})", rec->id, rec->kind);
      } catch (const std::exception& e) {
        log_->error("orchestrator: stored calibration {} cannot be read: {}", rec->id, e.what());
      }
    }
  }

  ~Impl() override { stop(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  /// The handlers and the status section hold the Impl (shared), so it lives as long as the
  /// daemon's registry; after stop() it refuses requests and ignores transitions. The Impl itself
  /// is the RunManager's driver for the same reason.
  void register_methods() {
    std::shared_ptr<Impl> self = shared_from_this();
    const auto guarded = [self](auto f) {
      return [self, f](const json& params, daemon::RpcSession& session) -> json {
        if (self->shutdown_) {
          throw daemon::RpcError(daemon::rpc_code::kInternalError, "the orchestrator has stopped");
        }
        return f(*self, params, session);
      };
    };
    auto& m = d_.methods();
    m.add("calibrate",
          guarded([](Impl& s, const json& p, daemon::RpcSession&) { return s.rpc_calibrate(p); }),
          "calibration or validation run {kind: base|tool|joint|validate, poses?, robust?, seed?}");
    m.add("test.start",
          guarded([](Impl& s, const json& p, daemon::RpcSession&) { return s.rpc_test_start(p); }),
          "ISO 9283 test run {test, cycles?, velocity_percent?, duration_s?, load_percent?, "
          "warm_up_cycles?}");
    m.add("calibration.get",
          guarded([](Impl& s, const json& p, daemon::RpcSession&) { return s.rpc_cal_get(p); }),
          "the current calibration");
    m.add("calibration.set",
          guarded([](Impl& s, const json& p, daemon::RpcSession&) { return s.rpc_cal_set(p); }),
          "load a known calibration {q_tracker_robot, t_tracker_robot_mm, p_flange_tool_mm}");
    d_.add_status_section("orchestrator", [self] { return self->status(); });
    d_.runs().set_driver(this);
  }

  void set_motion_permit(std::function<std::string()> f) { permit_ = std::move(f); }
  void on_run_state(std::function<void(bool, bool)> cb) { run_state_cb_ = std::move(cb); }

  void interlock_open(const std::string& reason) {
    if (shutdown_) return;
    robot_.stop();
    daemon::Daemon* d = &d_;
    d_.post([d, reason] {
      auto& rm = d->runs();
      const auto cur = rm.current();
      if (!rm.active() || !cur || cur->state == RunState::kPaused) return;
      try {
        (void)rm.apply(RunEvent::kPause, "interlock open: " + reason);
      } catch (const std::exception&) {
      }
    });
  }

  [[nodiscard]] std::string motion_refused() const { return permit_ ? permit_() : std::string(); }

  void start() {
    std::lock_guard lock(m_);
    if (worker_.joinable() || shutdown_) return;
    worker_ = std::thread([this] { worker(); });
  }

  void stop() {
    bool was_busy = false;
    {
      std::lock_guard lock(m_);
      if (shutdown_ && !worker_.joinable()) return;
      shutdown_ = true;
      was_busy = busy_;
    }
    cv_.notify_all();
    if (was_busy) robot_.stop();
    if (worker_.joinable()) worker_.join();
  }

  // ------------------------------------------------------------------ io thread

  void on_transition(std::int64_t run_id, const daemon::RunTransition& t) override {
    if (!t.accepted || shutdown_) return;
    bool stop_robot = false;
    {
      std::lock_guard lock(m_);
      if (run_id != run_id_) return;
      state_ = t.to;
      if (t.to == RunState::kPaused) {
        paused_ = true;
        pause_reason_ = t.reason;
        stop_robot = true;
      } else if (t.event == RunEvent::kResume) {
        paused_ = false;
        link_pause_ = false;
      }
      if (daemon::is_terminal(t.to)) {
        ended_ = true;
        paused_ = false;
        stop_robot = t.to != RunState::kDone;
      }
    }
    cv_.notify_all();
    if (stop_robot) robot_.stop();
    if (run_state_cb_) {
      // Cell outputs: "test running" while the run may move the robot (not while paused or
      // ended); "alarm" for a failed run, a drift alarm, or a pause caused by an interlock.
      bool alarm =
          t.to == RunState::kFailed ||
          (t.to == RunState::kPaused && t.reason.find("interlock open") != std::string::npos);
      {
        std::lock_guard lock(m_);
        alarm = alarm || alarmed_;
      }
      run_state_cb_(!daemon::is_terminal(t.to) && t.to != RunState::kPaused, alarm);
    }
  }

  json rpc_calibrate(const json& params) {
    daemon::RpcParams p(params, {"kind", "poses", "robust", "seed"});
    const std::string kind = *p.string("kind", true);
    Job job;
    if (kind == "validate") {
      job.type = JobType::kValidate;
    } else if (daemon::calibration_kind_from_string(kind)) {
      job.type = JobType::kCalibrate;
    } else {
      throw daemon::RpcParams::invalid("'kind' must be one of base, tool, joint, validate, got \"" +
                                       kind + "\"");
    }
    job.name = kind;
    job.kind = "calibrate." + kind;
    job.poses = static_cast<int>(p.integer("poses", 6, 1000, false).value_or(0));
    job.robust = p.boolean("robust", false).value_or(false);
    job.seed =
        static_cast<unsigned>(p.integer("seed", 0, 4294967295LL, false)
                                  .value_or(kind == "validate" ? o_.run.calibration.seed + 1000003U
                                                               : o_.run.calibration.seed));
    job.calibration = calibration();
    if ((kind == "tool" || kind == "validate") && !job.calibration) {
      throw daemon::RpcError(
          daemon::rpc_code::kNoCalibration,
          "no calibration: run calibrate first (" + kind + " needs the base registration)");
    }
    return begin(std::move(job), params);
  }

  json rpc_test_start(const json& params) {
    daemon::RpcParams p(params, {"test", "cycles", "velocity_percent", "duration_s", "load_percent",
                                 "warm_up_cycles"});
    Job job;
    job.type = JobType::kTest;
    job.name = *p.string("test", true);
    if (std::find(kTests.begin(), kTests.end(), job.name) == kTests.end()) {
      throw daemon::RpcParams::invalid(
          "'test' must be one of pose, multidirectional, distance, stabilisation, path, corner, "
          "velocity, posing_time, drift, got \"" +
          job.name + "\"");
    }
    job.kind = "test." + job.name;
    for (const auto& e : o_.test_plan) {
      if (e.test != job.name) continue;
      job.cycles = e.cycles;
      job.velocity_percent = e.velocity_percent;
      job.load_percent = e.load_percent;
      break;
    }
    job.cycles = static_cast<int>(p.integer("cycles", 1, 100000, false).value_or(job.cycles));
    job.velocity_percent =
        p.number("velocity_percent", 0.0, 100.0, false, true).value_or(job.velocity_percent);
    job.duration_s = p.number("duration_s", 0.0, 1e6, false, true).value_or(0.0);
    job.load_percent = p.number("load_percent", 0.0, 100.0, false).value_or(job.load_percent);
    job.warm_up_cycles = static_cast<int>(p.integer("warm_up_cycles", 0, 1000, false).value_or(0));
    job.calibration = calibration();
    if (!job.calibration) {
      throw daemon::RpcError(daemon::rpc_code::kNoCalibration,
                             "no calibration: run calibrate first");
    }
    return begin(std::move(job), params);
  }

  json begin(Job job, const json& params) {
    {
      std::lock_guard lock(m_);
      if (shutdown_) throw daemon::RpcError(daemon::rpc_code::kBusy, "the daemon is stopping");
      if (busy_) {
        throw daemon::RpcError(daemon::rpc_code::kBusy,
                               "run " + std::to_string(run_id_) + " is still finishing");
      }
    }
    if (const auto cur = d_.runs().current(); d_.runs().active() && cur) {
      throw daemon::RpcError(daemon::rpc_code::kBusy,
                             "run " + std::to_string(cur->id) + " is active (" +
                                 std::string(daemon::to_string(cur->state)) + ")");
    }
    std::int64_t id = 0;
    try {
      id = d_.runs().begin_run(job.kind, params.dump(), d_.config_snapshot_id());
    } catch (const daemon::RunError& e) {
      throw daemon::RpcError(daemon::rpc_code::kBusy, e.what());
    }
    job.run_id = id;
    {
      std::lock_guard lock(m_);
      run_id_ = id;
      busy_ = true;
      alarmed_ = false;
      paused_ = false;
      ended_ = false;
      link_pause_ = false;
      state_ = RunState::kConnecting;
      phase_ = "connecting";
      pending_ = std::move(job);
    }
    cv_.notify_all();
    return json{{"run_id", id}};
  }

  json rpc_cal_get(const json& params) {
    daemon::RpcParams p(params, {});
    const auto c = calibration();
    if (!c) return json{{"calibration", nullptr}, {"id", nullptr}};
    json out{{"id", c->id ? json(*c->id) : json(nullptr)}, {"calibration", c->to_json()}};
    if (c->id) {
      if (const auto rec = d_.storage().get_calibration(*c->id)) {
        out["kind"] = rec->kind;
        out["created_at_us"] = rec->created_at_us;
        out["run_id"] = rec->run_id ? json(*rec->run_id) : json(nullptr);
      }
    }
    return out;
  }

  json rpc_cal_set(const json& params) {
    daemon::RpcParams p(params, {"q_tracker_robot", "t_tracker_robot_mm", "p_flange_tool_mm"});
    const auto q = *p.numbers("q_tracker_robot", 4, 1e6, true);
    const auto t = *p.numbers("t_tracker_robot_mm", 3, 1e6, true);
    const auto tool = *p.numbers("p_flange_tool_mm", 3, 1e4, true);
    Eigen::Vector4d qv(q[0], q[1], q[2], q[3]);
    if (!(qv.norm() > 1e-9)) {
      throw daemon::RpcParams::invalid("'q_tracker_robot' must be a non-zero quaternion [w,x,y,z]");
    }
    qv.normalize();
    if (qv[0] < 0.0) qv = -qv;
    {
      std::lock_guard lock(m_);
      if (busy_) {
        throw daemon::RpcError(daemon::rpc_code::kBusy,
                               "run " + std::to_string(run_id_) +
                                   " is active; the calibration cannot change during a run");
      }
    }
    daemon::CellCalibration c;
    c.q_tracker_robot = {qv[0], qv[1], qv[2], qv[3]};
    c.t_tracker_robot_mm = {t[0], t[1], t[2]};
    c.p_flange_tool_mm = {tool[0], tool[1], tool[2]};
    json result = c.to_json();
    result["kind"] = "manual";
    const std::int64_t id = d_.storage().save_calibration(std::nullopt, "manual", result.dump());
    c.id = id;
    {
      std::lock_guard lock(m_);
      cal_ = c;
    }
    log_->info("orchestrator: calibration {} loaded (manual)", id);
    return json{{"id", id}, {"calibration", c.to_json()}};
  }

  [[nodiscard]] std::optional<daemon::CellCalibration> calibration() const {
    std::lock_guard lock(m_);
    return cal_;
  }

  [[nodiscard]] json status() const {
    std::lock_guard lock(m_);
    return json{{"busy", busy_},
                {"run_id", busy_ ? json(run_id_) : json(nullptr)},
                {"phase", phase_},
                {"latency_s", latency_s_},
                {"calibration_id", cal_ && cal_->id ? json(*cal_->id) : json(nullptr)}};
  }

 private:
  // ------------------------------------------------------------------ worker thread

  void worker() {
    for (;;) {
      Job job;
      {
        std::unique_lock lock(m_);
        cv_.wait(lock, [&] { return shutdown_ || pending_.has_value(); });
        if (shutdown_) return;
        job = std::move(*pending_);
        pending_.reset();
      }
      execute(job);
      {
        std::lock_guard lock(m_);
        busy_ = false;
        phase_ = "idle";
      }
    }
  }

  /// Per-run state of the worker.
  struct RunContext {
    Job job;
    std::int64_t t0_us = 0;
    int done = 0;
    int total = 0;
    int measurements = 0;
    int cycles_done = 0;
    std::optional<double> latest_deviation_mm;
    std::optional<double> duration_host_s;  ///< drift by time
    std::unique_ptr<daemon::OnlineCalibrationMonitor> monitor;
    json alarms = json::array();
    json path_metrics = json::array();
    std::vector<iso::PoseMeasurement> poses;
    std::vector<daemon::StationaryMeasurement> stationary;
    std::vector<iso::Trajectory> trajectories;  ///< path tests: one per cycle
    json settling = json::array();
    std::vector<iso::SettlingResult> settling_results;
    json posing = json::array();
    std::optional<iso::TestProgram> program;
    std::optional<iso::CommandPath> command_path;
    bool corners = false;
    Eigen::Vector3d last_target = Eigen::Vector3d::Constant(std::nan(""));
    std::optional<Step> last_measured;
    std::deque<double> latency_estimates;
    std::optional<daemon::LatencyEstimate> last_latency;
  };

  void execute(const Job& job) {
    RunContext ctx;
    ctx.job = job;
    ctx.t0_us = now_us();
    ctx_ = &ctx;
    bool ended_normally = false;
    try {
      if (job.type != JobType::kCalibrate && job.calibration) {
        // The innovation scale: what the calibration itself could not fit (its residual RMS,
        // which includes the robot's own pose errors), at least the tracker's noise.
        daemon::OnlineMonitorOptions mo;
        mo.noise_mm = std::max(mo.noise_mm, job.calibration->rms_mm / std::sqrt(3.0));
        ctx.monitor = std::make_unique<daemon::OnlineCalibrationMonitor>(*job.calibration, mo);
        if (job.calibration->id) d_.storage().set_run_calibration(job.run_id, *job.calibration->id);
      }
      connect();
      switch (job.type) {
        case JobType::kCalibrate:
          run_calibration();
          break;
        case JobType::kValidate:
          run_validation();
          break;
        case JobType::kTest:
          run_test();
          break;
      }
      save_common_results(ctx, "done");
      finish();
      ended_normally = true;
    } catch (const EndSignal&) {
    } catch (const RunFailure& e) {
      fail(e.what());
    } catch (const calib::CalibError& e) {
      fail(std::string("calibration failed: ") + e.what());
    } catch (const iso::Iso9283Error& e) {
      fail(std::string("ISO 9283 program: ") + e.what());
    } catch (const daemon::StorageError& e) {
      fail(e.what());  // "storage: ..."
    } catch (const std::exception& e) {
      fail(std::string("internal error: ") + e.what());
    }
    if (!ended_normally && !shutdown_) {
      try {
        save_common_results(ctx, "ended");
      } catch (const std::exception& e) {
        log_->error("run {}: cannot store its results: {}", job.run_id, e.what());
      }
    }
    ctx_ = nullptr;
  }

  void fail(const std::string& message) {
    log_->error("run {}: {}", ctx_->job.run_id, message);
    if (shutdown_) return;
    try {
      (void)post_apply(RunEvent::kFail, message);
    } catch (const EndSignal&) {
    }
  }

  // --- run manager access (posted to the io thread)

  /// Applies `event` on the io thread and waits for the outcome (nullopt: the run is not active,
  /// or the transition could not be stored: then `*storage_error` says why, if given).
  std::optional<daemon::RunTransition> post_apply(RunEvent event, const std::string& note,
                                                  std::string* storage_error = nullptr) {
    struct Outcome {
      std::optional<daemon::RunTransition> t;
      std::string storage_error;
    };
    auto pr = std::make_shared<std::promise<Outcome>>();
    auto fut = pr->get_future();
    daemon::Daemon* d = &d_;
    const std::int64_t id = ctx_->job.run_id;
    d_.post([d, pr, event, note, id] {
      Outcome out;
      try {
        auto& rm = d->runs();
        const auto cur = rm.current();
        if (rm.active() && cur && cur->id == id) out.t = rm.apply(event, note);
      } catch (const daemon::StorageError& e) {
        out.t.reset();
        out.storage_error = e.what();
      } catch (const std::exception&) {
        out.t.reset();
      }
      pr->set_value(std::move(out));
    });
    while (fut.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      if (shutdown_ || d_.io().stopped()) throw EndSignal{};
    }
    Outcome out = fut.get();
    if (storage_error != nullptr) *storage_error = std::move(out.storage_error);
    return std::move(out.t);
  }

  /// Applies a program event; a refusal caused by a pause or an end unwinds, a transition that
  /// cannot be stored pauses the run (like data that cannot be stored: the step is done again
  /// once the run resumes), any other refusal fails it.
  void advance(RunEvent event, const std::string& note = {}) {
    std::string storage_error;
    const auto t = post_apply(event, note, &storage_error);
    if (t && t->accepted) return;
    check();
    if (!storage_error.empty()) {
      throw LinkLost{"storage: the run's state cannot be recorded: " + storage_error, true};
    }
    throw RunFailure("the run state machine refused '" + std::string(daemon::to_string(event)) +
                     "': " + (t ? t->reason : std::string("the run is not active")));
  }

  void check() {
    std::lock_guard lock(m_);
    if (shutdown_ || ended_) throw EndSignal{};
    if (paused_) throw PauseSignal{};
  }

  [[nodiscard]] bool links_up() const { return robot_.connected() && tracker_.connected(); }

  /// Why the measured data cannot be stored (the database or the disk is full, ...), or "".
  [[nodiscard]] std::string storage_problem() const {
    const auto f = d_.storage().fault();
    return f ? "storage: " + *f : std::string();
  }

  [[nodiscard]] std::string link_problem() const {
    std::string s;
    if (!robot_.connected()) s += "robot: " + robot_.problem();
    if (!tracker_.connected())
      s += (s.empty() ? "" : "; ") + std::string("tracker: ") + tracker_.problem();
    return s;
  }

  /// Waits until `pred()` (true) or `deadline_us` (false); unwinds on pause, end and, with
  /// `watch_links`, on a link down for longer than a short grace period.
  bool wait_until(const std::function<bool()>& pred, std::int64_t deadline_us,
                  bool watch_links = true) {
    std::int64_t down_since = -1;
    for (;;) {
      check();
      // Data that cannot be stored stops the run (it is held, not dropped): no grace period, and
      // it resumes by itself once the held batch is committed.
      if (std::string why = storage_problem(); !why.empty()) throw LinkLost{std::move(why), true};
      if (watch_links) {
        if (!links_up()) {
          const std::int64_t t = now_us();
          if (down_since < 0) down_since = t;
          if (t - down_since > kLinkGraceUs) throw LinkLost{link_problem(), true};
        } else {
          down_since = -1;
        }
      }
      if (pred()) return true;
      if (now_us() >= deadline_us) return false;
      std::unique_lock lock(m_);
      cv_.wait_for(lock, std::chrono::milliseconds(5));
    }
  }

  /// Runs `f` until it completes: a pause (operator or link) waits for the resume and runs it
  /// again from the start (the pose is approached again).
  template <typename F>
  auto with_retry(F f) {
    for (int attempt = 0;; ++attempt) {
      try {
        return f(attempt);
      } catch (const PauseSignal&) {
        await_resume();
      } catch (const LinkLost& l) {
        pause_for(l);
        await_resume();
      }
    }
  }

  void pause_for(const LinkLost& l) {
    {
      std::lock_guard lock(m_);
      link_pause_ = l.auto_resume;
    }
    log_->warn("run {}: pausing: {}", ctx_->job.run_id, l.reason);
    const auto t = post_apply(RunEvent::kPause, l.reason);
    if (!t || !t->accepted) {
      // Already paused (by the operator or an interlock at the same moment), or ended.
      std::lock_guard lock(m_);
      if (shutdown_ || ended_) throw EndSignal{};
    }
  }

  void await_resume() {
    std::int64_t up_since = -1;
    set_phase("paused");
    progress("paused", "paused: " + pause_reason());
    for (;;) {
      bool auto_resume = false;
      {
        std::lock_guard lock(m_);
        if (shutdown_ || ended_) throw EndSignal{};
        if (!paused_) return;
        auto_resume = link_pause_ && o_.run.auto_resume;
      }
      if (auto_resume && links_up() && motion_refused().empty() && storage_problem().empty()) {
        const std::int64_t t = now_us();
        if (up_since < 0) up_since = t;
        if (t - up_since >= kLinkStableUs) {
          log_->info("run {}: links are back, resuming", ctx_->job.run_id);
          const auto tr = post_apply(RunEvent::kResume, "links restored (auto_resume)");
          if (!tr || !tr->accepted) {
            std::lock_guard lock(m_);
            if (shutdown_ || ended_) throw EndSignal{};
          }
          up_since = -1;
          continue;
        }
      } else {
        up_since = -1;
      }
      std::unique_lock lock(m_);
      cv_.wait_for(lock, std::chrono::milliseconds(10));
    }
  }

  std::string pause_reason() {
    std::lock_guard lock(m_);
    return pause_reason_;
  }

  void set_phase(const std::string& phase) {
    std::lock_guard lock(m_);
    phase_ = phase;
  }

  // --- connecting and finishing

  void connect() {
    with_retry([&](int) {
      set_phase("connecting");
      progress("connecting", "waiting for the robot and tracker links");
      const auto deadline = now_us() + static_cast<std::int64_t>(o_.run.connect_timeout_s * 1e6);
      if (!wait_until([&] { return links_up(); }, deadline, false)) {
        throw RunFailure("the links are not up after " + fmt(o_.run.connect_timeout_s) +
                         " s: " + link_problem());
      }
      advance(ctx_->job.type == JobType::kTest ? RunEvent::kConnected
                                               : RunEvent::kBeginCalibration);
      return 0;
    });
  }

  /// Ends the run: kProgramComplete from measuring (tests) or calibrating. A pause in between
  /// brings a test back to moving: the last pose is measured again (not recorded) to finish.
  void finish() {
    try {
      advance(RunEvent::kProgramComplete);
      return;
    } catch (const PauseSignal&) {
      await_resume();
    } catch (const LinkLost& l) {  // the transition could not be stored
      pause_for(l);
      await_resume();
    }
    with_retry([&](int) {
      if (ctx_->job.type == JobType::kTest && ctx_->last_measured) {
        (void)execute_step(*ctx_->last_measured, 0);
      }
      advance(RunEvent::kProgramComplete);
      return 0;
    });
  }

  // --- motion and measurement

  [[nodiscard]] double host_s(double program_s) const { return program_s / o_.time_scale; }
  [[nodiscard]] std::int64_t host_us(double program_s) const {
    return static_cast<std::int64_t>(program_s / o_.time_scale * 1e6);
  }

  [[nodiscard]] Eigen::Vector3d tool_offset() const {
    return ctx_->job.calibration ? vec(ctx_->job.calibration->p_flange_tool_mm)
                                 : vec(o_.p_flange_tool_mm);
  }

  kuka::MoveCommand command_for(const Step& s) const {
    if (s.type == iso::MotionType::kCirc) {
      throw RunFailure("step " + s.label + ": circular motions are not supported over EKI");
    }
    const Eigen::Matrix3d R =
        calib::rotation_from_kuka_abc_deg(s.abc_deg.x(), s.abc_deg.y(), s.abc_deg.z());
    const Eigen::Vector3d p = iso::TestCube::flange_position(s.target_mp, R, tool_offset());
    kuka::MoveCommand c;
    c.target = {p.x(), p.y(), p.z(), s.abc_deg.x(), s.abc_deg.y(), s.abc_deg.z()};
    if (s.type == iso::MotionType::kLin) {
      c.type = kuka::MotionType::kLin;
      c.velocity = s.velocity_mm_s.value_or(o_.run.path_velocity_mm_s * s.velocity_percent / 100.0);
      c.acceleration = o_.lin_acceleration_mm_s2;
    } else {
      c.type = kuka::MotionType::kPtp;
      c.velocity = s.velocity_percent;
      c.acceleration = o_.ptp_acceleration_percent;
    }
    c.blend_mm = s.blend_mm;
    c.tool = o_.eki_tool;
    c.base = o_.eki_base;
    return c;
  }

  void do_move(const kuka::MoveCommand& cmd, const std::string& label) {
    if (const std::string why = motion_refused(); !why.empty()) {
      throw LinkLost{"interlock open: " + why, false};
    }
    auto slot = std::make_shared<MoveSlot>();
    try {
      robot_.move(cmd, [slot](const daemon::MoveOutcome& o) {
        {
          std::lock_guard lock(slot->m);
          slot->outcome = o;
        }
        slot->done = true;
      });
    } catch (const kuka::EkiCommandRejected& e) {
      if (!robot_.connected()) throw LinkLost{"robot: " + robot_.problem(), true};
      throw RunFailure("move to " + label + " rejected: " + e.what());
    }
    const bool ok = wait_until([&] { return slot->done.load(); },
                               now_us() + host_us(o_.run.move_timeout_s), true);
    if (!ok) {
      robot_.stop();
      throw RunFailure("move to " + label + " not finished within " + fmt(o_.run.move_timeout_s) +
                       " s");
    }
    daemon::MoveOutcome out;
    {
      std::lock_guard lock(slot->m);
      out = slot->outcome;
    }
    switch (out.kind) {
      case daemon::MoveOutcome::Kind::kReached:
        return;
      case daemon::MoveOutcome::Kind::kError:
        throw RunFailure("robot error on the move to " + label + ": " + out.text);
      case daemon::MoveOutcome::Kind::kLinkLost:
        throw LinkLost{"robot link lost: " + out.text, true};
      case daemon::MoveOutcome::Kind::kStopped:
        check();  // stopped because of our pause or abort
        throw LinkLost{"the robot stopped the motion" + (out.text.empty() ? "" : ": " + out.text),
                       false};
    }
  }

  /// Waits for stabilisation after `t_arrived_us`; returns when it was reached.
  std::int64_t settle(const Step& s, std::int64_t t_arrived_us) {
    const std::int64_t window_us = host_us(o_.run.settling.window_s);
    const int min_frames = min_frames_for(window_us);
    double last_spread = -1.0;
    std::size_t last_n = 0;
    const bool ok = wait_until(
        [&] {
          const std::int64_t t = now_us();
          if (t - t_arrived_us < window_us) return false;
          const auto frames =
              visible(tracker_.history(o_.tracker_tool, std::max(t - window_us, t_arrived_us), t));
          last_n = frames.size();
          if (static_cast<int>(frames.size()) < min_frames) return false;
          last_spread = spread_rms_mm(frames);
          return last_spread <= o_.run.settling.tolerance_mm;
        },
        t_arrived_us + host_us(o_.run.settling.timeout_s), true);
    if (!ok) {
      if (static_cast<int>(last_n) < min_frames) {
        const std::int64_t t = now_us();
        throw too_few_frames(
            s.label, "settling",
            tracker_.history(o_.tracker_tool, std::max(t - window_us, t_arrived_us), t),
            min_frames);
      }
      throw RunFailure("no stabilisation at " + s.label + " within " +
                       fmt(o_.run.settling.timeout_s) + " s: marker spread " + fmt(last_spread) +
                       " mm RMS > run.settling.tolerance_mm " + fmt(o_.run.settling.tolerance_mm));
    }
    return now_us();
  }

  /// Frames a window must hold: a quarter of the nominal rate, at least 3. The tracker port polls
  /// the device, so on a loaded host (or a fast time scale) it sees fewer frames than the device
  /// makes; fewer frames make a noisier mean, not a wrong one.
  [[nodiscard]] int min_frames_for(std::int64_t window_us) const {
    const double expected = tracker_.frame_rate_hz() * static_cast<double>(window_us) * 1e-6;
    return std::max(3, static_cast<int>(0.25 * expected));
  }

  /// Why a window held too few visible frames: the marker was reported but not visible (occluded,
  /// out of volume: the operator must look, no automatic resume), or too few frames arrived at all
  /// (the tracker link or the host is too slow: resumes by itself like a link loss).
  [[nodiscard]] static LinkLost too_few_frames(const std::string& label, const char* window,
                                               const std::vector<daemon::TrackerObservation>& all,
                                               int min_frames) {
    const auto n_visible = static_cast<int>(
        std::count_if(all.begin(), all.end(), [](const auto& f) { return f.visible; }));
    const auto n_all = static_cast<int>(all.size());
    if (n_all >= min_frames) {
      return LinkLost{"marker not visible at " + label + " (" + std::to_string(n_visible) + " of " +
                          std::to_string(n_all) + " frames visible in the " + window + " window)",
                      false};
    }
    return LinkLost{"tracker: only " + std::to_string(n_all) + " frames in the " + window +
                        " window at " + label + " (at least " + std::to_string(min_frames) +
                        " needed)",
                    true};
  }

  daemon::StationaryMeasurement average(const Step& s, const kuka::MoveCommand& cmd,
                                        std::int64_t t_arrived_us, std::int64_t t_settled_us) {
    const std::int64_t t0 = t_settled_us;
    std::int64_t t1 = t0 + host_us(o_.run.measure_window_s);
    (void)wait_until(
        [&] {
          const auto l = tracker_.latest(o_.tracker_tool);
          return now_us() >= t1 && l && l->t_host_us >= t1;
        },
        t1 + host_us(o_.run.measure_window_s) + 2'000'000, true);
    const int min_frames = min_frames_for(t1 - t0);
    auto frames = visible(tracker_.history(o_.tracker_tool, t0, t1));
    if (static_cast<int>(frames.size()) < min_frames) {
      // Too few frames arrived (a slow poll under load): extend the window, the robot is still
      // held, for up to two more windows before giving up.
      const std::int64_t t_limit = t1 + 2 * (t1 - t0);
      (void)wait_until(
          [&] {
            t1 = now_us();
            frames = visible(tracker_.history(o_.tracker_tool, t0, t1));
            return static_cast<int>(frames.size()) >= min_frames || t1 >= t_limit;
          },
          t_limit + 1'000'000, true);
    }
    if (static_cast<int>(frames.size()) < min_frames) {
      throw too_few_frames(s.label, "measurement", tracker_.history(o_.tracker_tool, t0, t1),
                           min_frames);
    }
    const auto lat = static_cast<std::int64_t>(latency() * 1e6);
    const auto states = robot_.history(t0 - lat, t1 - lat);
    if (states.empty()) throw LinkLost{"robot: no RSI state in the measurement window", true};
    daemon::StationaryMeasurement m;
    m.label = s.label;
    m.index = s.index;
    m.cycle = s.cycle;
    m.t_host_us = (t0 + t1) / 2;
    m.pose_cmd_robot = cmd.target.as_array();
    m.pose_robot = mean_pose(states);
    const auto mm = mean_marker(frames);
    m.p_tracker_mm = mm.mean_mm;
    m.sd_tracker_mm = mm.sd_mm;
    m.tracker_frames = static_cast<int>(frames.size());
    m.robot_states = static_cast<int>(states.size());
    m.settle_s = static_cast<double>(t_settled_us - t_arrived_us) * 1e-6 * o_.time_scale;
    return m;
  }

  /// Moves, and for measured steps waits for arrival, stabilisation and the window. Test runs
  /// report arrived and settled; the step ends in `measuring` (measured) or `moving`.
  StepRecord execute_step(const Step& s, int attempt) {
    // A recorded path interrupted by a pause starts again from its start point.
    if (attempt > 0 && s.record_path && !s.measure && !std::isnan(ctx_->last_target.x())) {
      Step back = s;
      back.target_mp = ctx_->last_target;
      back.record_path = false;
      back.label = s.label + " (start again)";
      do_move(command_for(back), back.label);
    }
    const bool events = ctx_->job.type == JobType::kTest;
    const kuka::MoveCommand cmd = command_for(s);
    StepRecord r;
    set_phase("moving");
    progress("moving", "moving to " + s.label, &s);
    r.t_start_us = now_us();
    do_move(cmd, s.label);
    r.t_arrived_us = now_us();
    refresh_latency(r.t_start_us, r.t_arrived_us);
    if (s.measure) {
      if (events) advance(RunEvent::kArrived);
      set_phase("settling");
      progress("settling", "settling at " + s.label, &s);
      const std::int64_t t_settled = settle(s, r.t_arrived_us);
      if (events) advance(RunEvent::kSettled);
      set_phase("measuring");
      progress("measuring", "measuring at " + s.label, &s);
      r.measurement = average(s, cmd, r.t_arrived_us, t_settled);
    }
    if (s.dwell_s > 0.0) {
      const std::int64_t until = r.t_arrived_us + host_us(s.dwell_s);
      (void)wait_until([&] { return now_us() >= until; }, until, true);
    }
    r.t_end_us = now_us();
    return r;
  }

  /// Runs one step with pause handling; for measured steps of a test, records the measurement and
  /// reports it (kMeasured unless `last`).
  StepRecord run_step(const Step& s, bool last) {
    StepRecord r = with_retry([&](int attempt) { return execute_step(s, attempt); });
    ctx_->last_target = s.target_mp;
    ++ctx_->done;
    if (r.measurement) {
      ctx_->last_measured = s;
      on_measurement(s, *r.measurement);
      if (ctx_->job.type == JobType::kTest && !last) {
        try {
          advance(RunEvent::kMeasured);
        } catch (const PauseSignal&) {
          await_resume();  // resumes in moving: where kMeasured leads
        } catch (const LinkLost& l) {  // the transition could not be stored
          pause_for(l);
          await_resume();
        }
      }
    }
    return r;
  }

  void on_measurement(const Step& s, const daemon::StationaryMeasurement& m) {
    ++ctx_->measurements;
    ctx_->stationary.push_back(m);
    const auto& cal = ctx_->job.calibration;
    if (cal && ctx_->job.type == JobType::kTest) {
      const Eigen::Vector3d p = vec(cal->p_robot_from_tracker(m.p_tracker_mm));
      ctx_->latest_deviation_mm = (p - s.target_mp).norm();
      daemon::AttainedPose row;
      row.run_id = ctx_->job.run_id;
      row.test = ctx_->job.name;
      row.pose_index = pose_index(s);
      row.cycle = s.cycle;
      row.t_host_us = m.t_host_us;
      row.commanded = {s.target_mp.x(), s.target_mp.y(), s.target_mp.z(),
                       s.abc_deg.x(),   s.abc_deg.y(),   s.abc_deg.z()};
      row.attained = {p.x(), p.y(), p.z(), m.pose_robot[3], m.pose_robot[4], m.pose_robot[5]};
      row.label = s.label;
      row.direction = s.direction;
      if (s.cycle > 0 && !d_.storage().enqueue(row)) {
        log_->warn("run {}: storage queue full, attained pose {} cycle {} not stored",
                   ctx_->job.run_id, s.label, s.cycle);
      }
      if (s.cycle > 0) {
        iso::PoseMeasurement pm;
        pm.pose = s.label;
        pm.cycle = s.cycle;
        pm.direction = s.direction;
        pm.p_cmd_mm = s.target_mp;
        pm.p_mm = p;
        ctx_->poses.push_back(pm);
      }
    } else if (cal && ctx_->job.type == JobType::kValidate) {
      const Eigen::Vector3d p_t = vec(cal->p_robot_from_tracker(m.p_tracker_mm));
      const Eigen::Vector3d p_r = vec(cal->p_robot_marker(m.pose_robot));
      ctx_->latest_deviation_mm = (p_t - p_r).norm();
    }
    if (ctx_->monitor) {
      const daemon::OnlineUpdate u = ctx_->monitor->update(m);
      d_.publish("metrics", json{{"run_id", ctx_->job.run_id},
                                 {"name", "innovation_mm"},
                                 {"value", u.innovation_mm}});
      if (u.alarm) {
        const json alarm{{"t_host_us", m.t_host_us},
                         {"pose", s.label},
                         {"cycle", s.cycle},
                         {"reason", u.reason},
                         {"innovation_mm", u.innovation_mm},
                         {"chi2", u.chi2},
                         {"state", u.state}};
        ctx_->alarms.push_back(alarm);
        {
          std::lock_guard lock(m_);
          alarmed_ = true;
        }
        log_->warn("run {}: calibration drift alarm at {} (cycle {}): {}", ctx_->job.run_id,
                   s.label, s.cycle, u.reason);
        d_.publish("metrics",
                   json{{"run_id", ctx_->job.run_id}, {"name", "drift_alarm"}, {"value", alarm}});
        save("alarms", ctx_->alarms);
      }
    }
    if (ctx_->job.type == JobType::kTest) update_pose_characteristics();
    progress("measured", "measured " + s.label, &s);
  }

  static int pose_index(const Step& s) {
    if (s.label.size() == 2 && s.label[0] == 'P' && s.label[1] >= '1' && s.label[1] <= '5') {
      return s.label[1] - '0';
    }
    return s.index + 1;
  }

  // --- latency

  [[nodiscard]] double latency() const {
    std::lock_guard lock(m_);
    return latency_s_;
  }

  void refresh_latency(std::int64_t t_start_us, std::int64_t t_end_us) {
    const auto& cal = ctx_->job.calibration;
    if (!cal || t_end_us - t_start_us < 200'000) return;
    const auto robot = robot_.history(t_start_us, t_end_us);
    const auto frames = visible(tracker_.history(o_.tracker_tool, t_start_us, t_end_us + 200'000));
    if (robot.size() < 10 || frames.size() < 10) return;
    const auto est = daemon::estimate_latency(*cal, robot, frames);
    if (!est) return;
    ctx_->last_latency = est;
    ctx_->latency_estimates.push_back(est->latency_s);
    if (ctx_->latency_estimates.size() > 20) ctx_->latency_estimates.pop_front();
    double sum = 0.0;
    for (double v : ctx_->latency_estimates) sum += v;
    const double mean = sum / static_cast<double>(ctx_->latency_estimates.size());
    {
      std::lock_guard lock(m_);
      latency_s_ = mean;
    }
    d_.publish("metrics",
               json{{"run_id", ctx_->job.run_id}, {"name", "latency_s"}, {"value", mean}});
  }

  // --- calibration and validation

  std::vector<Eigen::Isometry3d> pose_set(int count, unsigned seed) const {
    calib::CalibrationPoseSetOptions po;
    po.count = count;
    po.tilt_deg = o_.run.calibration.tilt_deg;
    po.twist_deg = o_.run.calibration.twist_deg;
    po.seed = seed;
    const auto& abc = o_.run.orientation_abc_deg;
    return calib::calibration_pose_set(vec(o_.cube.centre_robot_mm), o_.cube.side_mm,
                                       calib::rotation_from_kuka_abc_deg(abc[0], abc[1], abc[2]),
                                       po);
  }

  /// Steps that put the measuring point at each pose's position with its orientation.
  std::vector<Step> steps_for(const std::vector<Eigen::Isometry3d>& poses,
                              const std::string& prefix) const {
    std::vector<Step> steps;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      Step s;
      s.label = prefix + (i + 1 < 10 ? "0" : "") + std::to_string(i + 1);
      s.index = static_cast<int>(i);
      s.type = iso::MotionType::kPtp;
      s.target_mp = poses[i].translation();
      s.abc_deg = calib::kuka_abc_deg_from_rotation(poses[i].rotation());
      s.velocity_percent = calibration_velocity_percent();
      s.measure = true;
      steps.push_back(s);
    }
    return steps;
  }

  [[nodiscard]] double calibration_velocity_percent() const {
    for (const auto& e : o_.test_plan) {
      if (e.test == "pose") return e.velocity_percent;
    }
    return 100.0;
  }

  void run_calibration() {
    const Job& job = ctx_->job;
    const int count = job.poses > 0 ? job.poses : o_.run.calibration.poses;
    const auto steps = steps_for(pose_set(count, job.seed), "cal");
    ctx_->total = static_cast<int>(steps.size()) + 1;
    for (const auto& s : steps) (void)run_step(s, false);

    set_phase("solving");
    progress("solving", "solving the " + job.name + " calibration", nullptr);
    daemon::CalibrationRequest req;
    req.kind = *daemon::calibration_kind_from_string(job.name);
    req.measurements = ctx_->stationary;
    req.p_flange_tool_mm =
        job.calibration ? job.calibration->p_flange_tool_mm : o_.p_flange_tool_mm;
    req.base = job.calibration;
    req.robust = job.robust;
    req.cube_centre_robot_mm = o_.cube.centre_robot_mm;
    daemon::CalibrationOutcome out = daemon::solve_calibration(req);
    const std::int64_t id = d_.storage().save_calibration(job.run_id, job.name, out.result.dump());
    d_.storage().set_run_calibration(job.run_id, id);
    out.calibration.id = id;
    json result = out.result;
    result["id"] = id;
    save("calibration", result);
    {
      std::lock_guard lock(m_);
      cal_ = out.calibration;
    }
    ++ctx_->done;
    log_->info("run {}: {} calibration {} stored (rms {:.4f} mm, TRE {:.4f} mm)", job.run_id,
               job.name, id, out.calibration.rms_mm, out.calibration.tre_mm);
    d_.publish("metrics", json{{"run_id", job.run_id},
                               {"name", "calibration_rms_mm"},
                               {"value", out.calibration.rms_mm}});
  }

  void run_validation() {
    const Job& job = ctx_->job;
    const int count = job.poses > 0 ? job.poses : o_.run.validation.poses;
    const auto steps = steps_for(pose_set(count, job.seed), "val");
    iso::ProgramBuilder b = builder(100.0, 1);
    const auto corners = b.rectangle_corners();
    const Eigen::Vector3d start = 0.5 * (corners[3] + corners[0]);
    std::vector<Eigen::Vector3d> loop{start, corners[0], corners[1], corners[2], corners[3], start};
    ctx_->total = static_cast<int>(steps.size() + loop.size()) + 1;
    for (const auto& s : steps) (void)run_step(s, false);

    // The closed path: PTP to its start, then LIN around the test-plane rectangle and back.
    const auto& abc = o_.run.orientation_abc_deg;
    std::int64_t t_path0 = 0;
    std::int64_t t_path1 = 0;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      Step s;
      s.label =
          i == 0 ? "path start" : (i + 1 == loop.size() ? "path end" : "E" + std::to_string(i));
      s.index = static_cast<int>(i);
      s.type = i == 0 ? iso::MotionType::kPtp : iso::MotionType::kLin;
      s.target_mp = loop[i];
      s.abc_deg = Eigen::Vector3d(abc[0], abc[1], abc[2]);
      s.velocity_percent = 50.0;
      s.record_path = i > 0;
      const auto r = with_retry([&](int attempt) {
        if (attempt > 0 && i > 0) throw_restart_path();
        return execute_step(s, 0);
      });
      ctx_->last_target = s.target_mp;
      ++ctx_->done;
      if (i == 0) t_path0 = r.t_end_us;
      t_path1 = r.t_end_us;
    }
    const auto lat = static_cast<std::int64_t>(latency() * 1e6);
    const auto path_robot = robot_.history(t_path0, t_path1);
    const auto path_tracker =
        visible(tracker_.history(o_.tracker_tool, t_path0 + lat, t_path1 + lat));

    set_phase("solving");
    progress("solving", "validation report", nullptr);
    json report =
        daemon::validation_report(*job.calibration, ctx_->stationary, path_robot, path_tracker,
                                  latency(), o_.run.validation.tolerance_mm);
    report["calibration_id"] = job.calibration->id ? json(*job.calibration->id) : json(nullptr);
    save("validation", report);
    ++ctx_->done;
    d_.publish("metrics", json{{"run_id", job.run_id},
                               {"name", "validation_pass"},
                               {"value", report.value("pass", false)}});
  }

  /// A closed validation path interrupted by a pause cannot be stitched together: the run fails
  /// with a clear reason rather than reporting a broken path.
  [[noreturn]] static void throw_restart_path() {
    throw RunFailure(
        "the validation path was interrupted by a pause; run calibrate validate again");
  }

  // --- ISO 9283 tests

  iso::ProgramBuilder builder(double velocity_percent, int cycles) const {
    iso::ProgramOptions po;
    po.plane = plane_number(o_.cube.plane);
    po.fraction = o_.cube.fraction;
    const auto& abc = o_.run.orientation_abc_deg;
    po.abc_deg = Eigen::Vector3d(abc[0], abc[1], abc[2]);
    po.velocity_percent = velocity_percent;
    po.rated_velocity_mm_s = o_.run.path_velocity_mm_s;
    po.dwell_s = o_.run.dwell_s;
    po.settle_dwell_s = o_.run.settle_dwell_s;
    if (cycles > 0) {
      po.pose_cycles = static_cast<std::size_t>(cycles);
      po.dynamic_cycles = static_cast<std::size_t>(cycles);
      po.path_cycles = static_cast<std::size_t>(cycles);
    }
    po.warm_up = {static_cast<std::size_t>(ctx_ ? ctx_->job.warm_up_cycles : 0), 0.0};
    po.load.percent_of_rated = ctx_ ? ctx_->job.load_percent : 100.0;
    po.p_flange_mp_mm = tool_offset();
    if (ctx_ && ctx_->job.duration_s > 0.0) po.drift_duration_s = ctx_->job.duration_s;
    return iso::ProgramBuilder(iso::TestCube(vec(o_.cube.centre_robot_mm), o_.cube.side_mm), po);
  }

  static Step step_of(const iso::MotionSegment& m, int index, int cycle) {
    Step s;
    s.label = m.label;
    s.index = index;
    s.cycle = cycle;
    s.type = m.type;
    s.target_mp = m.target_mm;
    s.abc_deg = m.abc_deg;
    s.velocity_percent = m.velocity.percent_of_rated;
    s.velocity_mm_s = m.velocity.mm_s;
    s.blend_mm = m.blend_mm;
    s.dwell_s = m.dwell_s;
    s.measure = m.measure;
    s.record_path = m.record_path;
    s.direction = m.direction_id;
    return s;
  }

  void run_test() {
    const Job& job = ctx_->job;
    iso::ProgramBuilder b = builder(job.velocity_percent, job.cycles);
    const std::string& t = job.name;
    iso::TestProgram p = t == "pose"               ? b.pose_accuracy_repeatability()
                         : t == "multidirectional" ? b.multidirectional()
                         : t == "distance"         ? b.distance()
                         : t == "stabilisation"    ? b.stabilisation_overshoot()
                         : t == "path"             ? b.linear_path()
                         : t == "corner"           ? b.rectangle(false)
                         : t == "velocity"         ? b.path_velocity()
                         : t == "posing_time"      ? b.minimum_posing_time()
                                                   : b.drift();
    const bool by_time = t == "drift" && job.duration_s > 0.0;
    if (t == "drift" && !by_time) p.duration_s = 0.0;
    if (t == "drift" && by_time) ctx_->duration_host_s = host_s(job.duration_s);
    if (t == "path" || t == "velocity") {
      iso::CommandPath cp = iso::CommandPath::line(b.poses().pose(2), b.poses().pose(4));
      cp.set_velocity_mm_s(o_.run.path_velocity_mm_s * job.velocity_percent / 100.0);
      ctx_->command_path = cp;
    } else if (t == "corner") {
      iso::CommandPath cp = iso::CommandPath::rectangle(b.rectangle_corners());
      cp.set_velocity_mm_s(o_.run.path_velocity_mm_s * job.velocity_percent / 100.0);
      ctx_->command_path = cp;
      ctx_->corners = true;
    }
    ctx_->program = p;
    const bool needs_end = p.cycle.empty() || !p.cycle.back().measure;
    const int per_cycle = static_cast<int>(p.cycle.size());
    const int cycles = by_time ? 0 : static_cast<int>(p.cycles);
    ctx_->total = static_cast<int>(p.setup.size()) +
                  static_cast<int>(p.warm_up.cycles) * per_cycle + cycles * per_cycle +
                  (needs_end ? 1 : 0);
    if (by_time) ctx_->total = 0;

    for (std::size_t i = 0; i < p.setup.size(); ++i) {
      Step s = step_of(p.setup[i], static_cast<int>(i), 0);
      s.measure = false;
      (void)run_step(s, false);
    }
    for (std::size_t w = 0; w < p.warm_up.cycles; ++w) {
      for (std::size_t i = 0; i < p.cycle.size(); ++i) {
        Step s = step_of(p.cycle[i], static_cast<int>(i), 0);
        s.label = "warm-up " + s.label;
        s.measure = false;
        s.record_path = false;
        (void)run_step(s, false);
      }
    }
    const std::int64_t t_cycles0 = now_us();
    for (int c = 1;; ++c) {
      if (by_time) {
        if (static_cast<double>(now_us() - t_cycles0) * 1e-6 >= *ctx_->duration_host_s) break;
      } else if (c > cycles) {
        break;
      }
      run_cycle(p, c, !needs_end && !by_time && c == cycles);
      ctx_->cycles_done = c;
    }
    if (needs_end || by_time) {
      // End on a stationary measurement so the run finishes from `measuring`.
      Step s;
      s.label = "end";
      s.index = 0;
      s.cycle = 0;
      s.type = iso::MotionType::kPtp;
      s.target_mp = ctx_->last_target;
      const auto& abc = o_.run.orientation_abc_deg;
      s.abc_deg = Eigen::Vector3d(abc[0], abc[1], abc[2]);
      s.velocity_percent = job.velocity_percent;
      s.measure = true;
      (void)run_step(s, true);
    }
  }

  void run_cycle(const iso::TestProgram& p, int cycle, bool last_cycle) {
    iso::Trajectory cycle_traj;
    cycle_traj.cycle = cycle;
    bool recorded = false;
    for (std::size_t i = 0; i < p.cycle.size(); ++i) {
      const Step s = step_of(p.cycle[i], static_cast<int>(i), cycle);
      const Eigen::Vector3d start = ctx_->last_target;
      const bool last = last_cycle && i + 1 == p.cycle.size();
      const StepRecord r = run_step(s, last);
      if (!s.record_path) continue;
      const std::int64_t pre_us = host_us(0.2);
      const std::int64_t t_from = r.t_start_us - pre_us;
      const auto lat = static_cast<std::int64_t>(latency() * 1e6);
      const auto frames = tracker_.history(o_.tracker_tool, t_from + lat, r.t_end_us + lat);
      const auto& cal = *ctx_->job.calibration;
      iso::Trajectory tr = to_trajectory(frames, cal, ctx_->t0_us + lat, o_.time_scale, cycle);
      if (ctx_->job.name == "stabilisation" || ctx_->job.name == "posing_time") {
        analyse_dynamic(s, tr);
      } else {
        append(cycle_traj, tr);
        recorded = true;
      }
      if (s.type == iso::MotionType::kLin && !std::isnan(start.x())) {
        json pm = daemon::path_metrics(cal, arr3(start), arr3(s.target_mp),
                                       robot_.history(r.t_start_us, r.t_end_us), visible(frames),
                                       latency());
        pm["label"] = s.label;
        pm["cycle"] = cycle;
        ctx_->path_metrics.push_back(pm);
        if (pm.contains("vs_command") && pm["vs_command"].contains("max_mm")) {
          d_.publish("metrics", json{{"run_id", ctx_->job.run_id},
                                     {"name", "path_error_max_mm"},
                                     {"value", pm["vs_command"]["max_mm"]}});
        }
      }
    }
    if (recorded) {
      ctx_->trajectories.push_back(std::move(cycle_traj));
      update_path_characteristics();
    }
    if (!ctx_->path_metrics.empty()) save("path_metrics", ctx_->path_metrics);
  }

  void analyse_dynamic(const Step& s, const iso::Trajectory& tr) {
    try {
      if (ctx_->job.name == "stabilisation") {
        if (!s.measure) return;
        const iso::SettlingResult r = iso::analyze_settling(tr);
        ctx_->settling_results.push_back(r);
        ctx_->settling.push_back({{"pose", s.label},
                                  {"cycle", s.cycle},
                                  {"stabilisation_time_s", r.stabilisation_time_s},
                                  {"overshoot_mm", r.overshoot_mm},
                                  {"t_first_entry_s", r.t_first_entry_s - tr.t_s.front()},
                                  {"final", arr(r.final_mm)}});
      } else {
        if (!s.measure) return;
        const iso::PosingTimeResult r = iso::analyze_posing_time(tr);
        ctx_->posing.push_back({{"step", s.label},
                                {"cycle", s.cycle},
                                {"posing_time_s", r.posing_time_s},
                                {"step_mm", r.step_mm}});
      }
    } catch (const iso::Iso9283Error& e) {
      log_->warn("run {}: {} cycle {}: {}", ctx_->job.run_id, s.label, s.cycle, e.what());
      (s.measure && ctx_->job.name == "stabilisation" ? ctx_->settling : ctx_->posing)
          .push_back({{"pose", s.label}, {"cycle", s.cycle}, {"error", e.what()}});
    }
  }

  json program_json() const {
    const auto& p = *ctx_->program;
    return json{{"name", p.name},
                {"characteristic", p.characteristic},
                {"clause", p.clause},
                {"notes", p.notes},
                {"cycles", p.duration_s > 0.0 ? json(nullptr) : json(p.cycles)},
                {"duration_s", p.duration_s > 0.0 ? json(p.duration_s) : json(nullptr)},
                {"load_percent", p.load.percent_of_rated}};
  }

  void update_pose_characteristics() {
    const std::string& t = ctx_->job.name;
    const bool pose_type = t == "pose" || t == "multidirectional" || t == "distance" ||
                           t == "drift" || t == "stabilisation" || t == "posing_time";
    json j;
    if (pose_type) {
      // Only groups with two or more cycles can be analysed yet.
      std::map<std::pair<std::string, std::string>, int> n;
      for (const auto& m : ctx_->poses) ++n[{m.pose, m.direction}];
      std::vector<iso::PoseMeasurement> usable;
      int max_cycle = 0;
      for (const auto& m : ctx_->poses) {
        if (n[{m.pose, m.direction}] >= 2) usable.push_back(m);
        max_cycle = std::max(max_cycle, m.cycle);
      }
      iso::PoseOptions po;
      if (t == "drift" && max_cycle >= 4) {
        po.drift_cycles = static_cast<std::size_t>(std::min(10, max_cycle / 2));
      }
      if (!usable.empty()) {
        try {
          j = daemon::iso_pose_report_json(iso::analyze_poses(usable, po), po, false);
        } catch (const iso::Iso9283Error& e) {
          j["error"] = e.what();
        }
      }
    }
    if (t == "stabilisation") {
      j["stabilisation"] = ctx_->settling;
      if (!ctx_->settling_results.empty()) {
        const auto sum = iso::combine(ctx_->settling_results);
        j["stabilisation_time_s"] = sum.stabilisation_time_s;
        j["overshoot_mm"] = sum.overshoot_mm;
      }
      j["settling_conventions"] = {{"band_mm", iso::SettlingOptions{}.band_mm},
                                   {"time_combination", "mean"},
                                   {"overshoot_combination", "max"}};
    }
    if (t == "posing_time") {
      j["posing_time"] = ctx_->posing;
      double sum = 0.0;
      int n_ok = 0;
      for (const auto& e : ctx_->posing) {
        if (e.contains("posing_time_s")) {
          sum += e["posing_time_s"].get<double>();
          ++n_ok;
        }
      }
      j["mean_posing_time_s"] = n_ok > 0 ? json(sum / n_ok) : json(nullptr);
    }
    if (j.is_null()) return;
    save_characteristics(j);
  }

  void update_path_characteristics() {
    if (!ctx_->command_path || ctx_->trajectories.size() < 2) return;
    const iso::CommandPath& cp = *ctx_->command_path;
    iso::PathOptions po;
    iso::CornerOptions co;
    json j;
    try {
      j = daemon::iso_path_report_json(iso::analyze_path(cp, ctx_->trajectories, po));
      if (ctx_->corners) {
        daemon::add_iso_corner_report_json(j, iso::analyze_corners(cp, ctx_->trajectories, co));
      }
    } catch (const iso::Iso9283Error& e) {
      j = json{{"error", e.what()}};
      log_->warn("run {}: path characteristics: {}", ctx_->job.run_id, e.what());
    }
    j["command"] = {{"type", ctx_->corners ? "rectangle" : "line"},
                    {"length_mm", cp.length_mm()},
                    {"velocity_mm_s", cp.velocity_mm_s()},
                    {"cycles", ctx_->trajectories.size()}};
    j["conventions"] = daemon::iso_path_conventions_json(po, co, iso::WeavingOptions{});
    save_characteristics(j);
  }

  void save_characteristics(json j) {
    j["test"] = ctx_->job.name;
    j["program"] = program_json();
    j["has_orientation"] = false;
    j["note"] = kPositionOnly;
    j["calibration_id"] = ctx_->job.calibration && ctx_->job.calibration->id
                              ? json(*ctx_->job.calibration->id)
                              : json(nullptr);
    save("characteristics", j);
  }

  void save_common_results(RunContext& ctx, const std::string& how) {
    (void)how;
    const auto& job = ctx.job;
    if (ctx.monitor) {
      save("alarms", ctx.alarms);
      save("online_calibration", json{{"alarmed", ctx.monitor->alarmed()},
                                      {"current", ctx.monitor->current().to_json()}});
    }
    if (job.type == JobType::kTest) save("path_metrics", ctx.path_metrics);
    json lat{{"latency_s", latency()}, {"estimates", ctx.latency_estimates.size()}};
    if (ctx.last_latency) {
      lat["last"] = {{"latency_s", ctx.last_latency->latency_s},
                     {"peak", ctx.last_latency->peak},
                     {"samples", ctx.last_latency->samples}};
    }
    if (ctx.latency_estimates.empty()) {
      lat["note"] = job.calibration ? "no motion long enough to estimate the latency"
                                    : "no calibration yet: the latency is not estimated";
    }
    save("latency", lat);
    const auto cal_id = job.type == JobType::kCalibrate ? calibration() : job.calibration;
    save("summary",
         json{{"test", job.type == JobType::kTest ? job.name : job.kind},
              {"kind", job.kind},
              {"cycles", job.type == JobType::kTest ? json(ctx.cycles_done) : json(nullptr)},
              {"poses", ctx.measurements},
              {"steps", ctx.done},
              {"velocity_percent",
               job.type == JobType::kTest ? job.velocity_percent : calibration_velocity_percent()},
              {"time_scale", o_.time_scale},
              {"wall_s", static_cast<double>(now_us() - ctx.t0_us) * 1e-6},
              {"calibration_id",
               cal_id && cal_id->id && (job.type != JobType::kCalibrate || how == "done")
                   ? json(*cal_id->id)
                   : json(nullptr)},
              {"latency_s", latency()},
              {"alarms", ctx.alarms.size()}});
  }

  void save(const std::string& name, const json& value) {
    try {
      d_.storage().save_result(ctx_->job.run_id, name, value.dump());
    } catch (const std::exception& e) {
      log_->error("run {}: cannot store result '{}': {}", ctx_->job.run_id, name, e.what());
    }
  }

  void progress(const std::string& phase, const std::string& message, const Step* s = nullptr) {
    const RunContext& c = *ctx_;
    std::optional<double> eta;
    const double elapsed = static_cast<double>(now_us() - c.t0_us) * 1e-6;
    if (c.duration_host_s) {
      eta = std::max(0.0, *c.duration_host_s - elapsed);
    } else if (c.done > 0 && c.total > c.done) {
      eta = elapsed / c.done * (c.total - c.done);
    } else if (c.total > 0 && c.done >= c.total) {
      eta = 0.0;
    }
    d_.publish("progress", json{{"run_id", c.job.run_id},
                                {"kind", c.job.kind},
                                {"phase", phase},
                                {"done", c.done},
                                {"total", c.total},
                                {"eta_s", nullable(eta)},
                                {"pose", s ? json(s->label) : json(nullptr)},
                                {"cycle", s ? json(s->cycle) : json(nullptr)},
                                {"latest_deviation_mm", nullable(c.latest_deviation_mm)},
                                {"message", message}});
  }

  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
  }

  static constexpr std::int64_t kLinkGraceUs = 300'000;   ///< a link down this long pauses
  static constexpr std::int64_t kLinkStableUs = 500'000;  ///< and must be up this long to resume

  daemon::Daemon& d_;
  daemon::RobotPort& robot_;
  daemon::TrackerPort& tracker_;
  OrchestratorOptions o_;
  std::shared_ptr<spdlog::logger> log_;

  mutable std::mutex m_;
  std::condition_variable cv_;
  std::atomic<bool> shutdown_{false};
  std::optional<Job> pending_;
  bool busy_ = false;
  std::int64_t run_id_ = 0;
  bool paused_ = false;
  bool ended_ = false;
  bool link_pause_ = false;
  bool alarmed_ = false;
  std::function<std::string()> permit_;
  std::function<void(bool, bool)> run_state_cb_;
  std::string pause_reason_;
  RunState state_ = RunState::kConnecting;
  std::string phase_ = "idle";
  std::optional<daemon::CellCalibration> cal_;
  double latency_s_ = 0.0;
  std::thread worker_;

  RunContext* ctx_ = nullptr;  ///< worker thread only
};

RunOrchestrator::RunOrchestrator(daemon::Daemon& daemon, daemon::RobotPort& robot,
                                 daemon::TrackerPort& tracker, OrchestratorOptions options)
    : impl_(std::make_shared<Impl>(daemon, robot, tracker, std::move(options))) {
  impl_->register_methods();
}

RunOrchestrator::~RunOrchestrator() { stop(); }

void RunOrchestrator::start() { impl_->start(); }
void RunOrchestrator::set_motion_permit(std::function<std::string()> open_reason) {
  impl_->set_motion_permit(std::move(open_reason));
}
void RunOrchestrator::on_run_state(std::function<void(bool, bool)> cb) {
  impl_->on_run_state(std::move(cb));
}
void RunOrchestrator::interlock_open(const std::string& reason) { impl_->interlock_open(reason); }
void RunOrchestrator::stop() { impl_->stop(); }

void RunOrchestrator::on_transition(std::int64_t run_id, const daemon::RunTransition& transition) {
  impl_->on_transition(run_id, transition);
}

std::optional<daemon::CellCalibration> RunOrchestrator::calibration() const {
  return impl_->calibration();
}

nlohmann::json RunOrchestrator::status() const { return impl_->status(); }

}  // namespace cellbench::orchestrator
