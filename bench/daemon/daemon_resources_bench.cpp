// cellbenchd memory and CPU over a calibration, a standard pose test and a time-scaled drift run,
// and the wall time of the pose test.
//
// Starts the built cellbenchd on config/sim.json (the simulated KRC, tracker and PLC run inside
// the daemon's process, so its RSS and CPU include them) with sim.time_scale = --time-scale,
// samples VmRSS / VmHWM from /proc/<pid>/status and utime+stime from /proc/<pid>/stat every
// --sample-ms, and drives through the control socket: a calibration (`calibrate` joint, or the
// simulator's truth with --set-calibration), `test.start pose` (--pose-cycles, 5 poses), and
// `test.start drift` with duration_s = --drift-hours * 3600 (program = simulated seconds).
// Prints RSS at start / after calibration / after the pose test / after the drift run, the
// maximum, the RSS slope over the drift run (least squares: whole run, second half, and from
// 75 s after the daemon's start, when the ports' 60 s host histories are full), CPU
// seconds per simulated hour, and the pose test's wall time from test.start to `done`.
//
// Exit status: 0, or 1 if the daemon dies or exits non-zero, a run does not end `done`, or a
// timeout passes.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/test/daemon_process.hpp"
#include "cellbench/test/rpc_connection.hpp"
#include "harness_support.hpp"

namespace {

using namespace cellbench;
using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// Samples /proc/<pid> on its own thread until destroyed.
class ProcSampler {
 public:
  ProcSampler(pid_t pid, std::chrono::milliseconds period)
      : pid_(pid), t0_(Clock::now()), thread_([this, period] { loop(period); }) {}
  ~ProcSampler() {
    {
      const std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  ProcSampler(const ProcSampler&) = delete;
  ProcSampler& operator=(const ProcSampler&) = delete;

  /// A reading now (also stored).
  bench::ProcSample now() {
    auto s = bench::read_proc(pid_);
    if (!s) throw std::runtime_error("cellbenchd (pid " + std::to_string(pid_) + ") is gone");
    s->t_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    const std::lock_guard lock(mutex_);
    samples_.push_back(*s);
    return *s;
  }
  std::vector<bench::ProcSample> samples() const {
    const std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  void loop(std::chrono::milliseconds period) {
    std::unique_lock lock(mutex_);
    while (!stop_) {
      lock.unlock();
      auto s = bench::read_proc(pid_);
      lock.lock();
      if (s) {
        s->t_s = std::chrono::duration<double>(Clock::now() - t0_).count();
        samples_.push_back(*s);
      }
      cv_.wait_for(lock, period, [this] { return stop_; });
    }
  }
  pid_t pid_;
  Clock::time_point t0_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::vector<bench::ProcSample> samples_;
  std::thread thread_;
};

/// Least-squares slope of RSS [KiB] over host time [s], for samples with t in [t0, t1].
double rss_slope_kib_per_s(const std::vector<bench::ProcSample>& v, double t0, double t1) {
  double n = 0, st = 0, sr = 0, stt = 0, str = 0;
  for (const auto& s : v) {
    if (s.t_s < t0 || s.t_s > t1) continue;
    const double r = static_cast<double>(s.rss_kib);
    n += 1;
    st += s.t_s;
    sr += r;
    stt += s.t_s * s.t_s;
    str += s.t_s * r;
  }
  const double d = n * stt - st * st;
  return n >= 3 && d > 0 ? (n * str - st * sr) / d : 0.0;
}

struct Phase {
  std::string name;
  bench::ProcSample before, after;
  double wall_s = 0.0;
  double sim_h = 0.0;  ///< simulated hours
};

int run(int argc, char** argv) {
  CLI::App app{"cellbenchd RSS and CPU over calibration, pose test and drift run"};
  std::string daemon_binary = CELLBENCHD;
  std::string sim_json = CELLBENCH_SIM_JSON;
  double time_scale = 20.0;
  double drift_hours = 1.0;
  int pose_cycles = 30;
  int sample_ms = 250;
  bool set_calibration = false;
  bool keep = false;
  std::string csv;
  app.add_option("--cellbenchd", daemon_binary, "the daemon binary")->capture_default_str();
  app.add_option("--sim-json", sim_json, "base configuration")->capture_default_str();
  app.add_option("--time-scale", time_scale, "sim.time_scale (0, 100]")->capture_default_str();
  app.add_option("--drift-hours", drift_hours, "drift run length, simulated hours (0: skip)")
      ->capture_default_str();
  app.add_option("--pose-cycles", pose_cycles, "cycles of the pose test (0: skip)")
      ->capture_default_str();
  app.add_option("--sample-ms", sample_ms, "/proc sampling period")->capture_default_str();
  app.add_flag("--set-calibration", set_calibration,
               "calibration.set with the simulator's truth instead of a joint calibration run");
  app.add_flag("--keep", keep, "keep the scratch directory (config, database, daemon log)");
  app.add_option("--csv", csv, "write every /proc sample (t_s, rss_kib, hwm_kib, cpu_s) here");
  CLI11_PARSE(app, argc, argv);

  bench::ScratchDir dir("resources", keep);
  const json doc =
      test::DaemonProcess::sim_config(sim_json, {{"sim", {{"time_scale", time_scale}}}});
  test::DaemonProcess daemon(daemon_binary, dir.path() / "daemon", doc);
  auto fail = [&](const std::string& why) {
    std::fprintf(stderr, "daemon_resources_bench: FAILED: %s\n---- cellbenchd log (end) ----\n%s\n",
                 why.c_str(), daemon.log(6000).c_str());
    dir.keep();
    std::fprintf(stderr, "scratch directory kept: %s\n", dir.path().c_str());
    return 1;
  };

  std::printf(
      "daemon_resources_bench: time scale %g, pose test %d cycles, drift %g simulated h, "
      "dir %s\n",
      time_scale, pose_cycles, drift_hours, dir.path().c_str());
  std::fflush(stdout);
  daemon.start();
  std::unique_ptr<test::RpcConnection> rpc;
  try {
    rpc = daemon.connect(60s);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  rpc->subscribe({"state"});
  const pid_t pid = rpc->result("status")["pid"].get<pid_t>();
  ProcSampler sampler(pid, std::chrono::milliseconds(sample_ms));

  // Links up (EKI, RSI, tracker) before the start figure.
  const auto t_up = Clock::now();
  for (;;) {
    const json s = rpc->result("status");
    if (s["robot"].value("connected", false) && s["tracker"].value("connected", false)) break;
    if (Clock::now() - t_up > 60s) return fail("devices not connected after 60 s: " + s.dump());
    std::this_thread::sleep_for(100ms);
  }
  const bench::ProcSample start = sampler.now();

  // One run: starts it, waits for `done`, returns the phase figures.
  auto run_phase = [&](const std::string& name, const std::string& method, const json& params,
                       double sim_h_expected,
                       std::chrono::seconds timeout) -> std::optional<Phase> {
    Phase ph;
    ph.name = name;
    ph.before = sampler.now();
    const auto t0 = Clock::now();
    json r;
    for (;;) {
      r = rpc->call(method, params);
      if (!r.contains("error") || r["error"].value("code", 0) != -32012) break;
      std::this_thread::sleep_for(100ms);  // the previous run is still storing its results
    }
    if (!r.contains("result")) {
      fail(method + ": " + r.dump());
      return std::nullopt;
    }
    const auto id = r["result"]["run_id"].get<std::int64_t>();
    const json end = bench::wait_run_end(*rpc, id, timeout);
    ph.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    ph.after = sampler.now();
    if (end.value("to", "") != "done") {
      fail(name + " (run " + std::to_string(id) +
           ") did not end done: " + (end.is_null() ? std::string("timeout") : end.dump()));
      return std::nullopt;
    }
    ph.sim_h = sim_h_expected > 0 ? sim_h_expected : ph.wall_s * time_scale / 3600.0;
    std::printf("  %-12s run %lld done in %.1f s wall\n", name.c_str(), static_cast<long long>(id),
                ph.wall_s);
    std::fflush(stdout);
    return ph;
  };

  std::vector<Phase> phases;
  bench::ProcSample after_cal = start;
  if (set_calibration) {
    rpc->result("calibration.set", bench::true_calibration(doc));
  } else {
    auto ph = run_phase("calibration", "calibrate", {{"kind", "joint"}}, 0.0, 3600s);
    if (!ph) return 1;
    after_cal = ph->after;
    phases.push_back(*ph);
  }
  std::optional<Phase> pose, drift;
  if (pose_cycles > 0) {
    pose = run_phase("pose test", "test.start", {{"test", "pose"}, {"cycles", pose_cycles}}, 0.0,
                     std::chrono::seconds(static_cast<int>(36000 / time_scale) + 600));
    if (!pose) return 1;
    phases.push_back(*pose);
  }
  if (drift_hours > 0) {
    const auto timeout =
        std::chrono::seconds(static_cast<int>(drift_hours * 3600 / time_scale) + 600);
    drift =
        run_phase("drift run", "test.start",
                  {{"test", "drift"}, {"duration_s", drift_hours * 3600.0}}, drift_hours, timeout);
    if (!drift) return 1;
    phases.push_back(*drift);
  }
  const json status = rpc->result("status");
  const bench::ProcSample end = sampler.now();
  rpc.reset();
  const auto samples = sampler.samples();
  const auto exit_status = daemon.terminate(60s);
  if (!exit_status || *exit_status != 0) {
    return fail("cellbenchd did not exit cleanly on SIGTERM (" +
                (exit_status ? "status " + std::to_string(*exit_status) : std::string("timeout")) +
                ")");
  }

  if (!csv.empty()) {
    std::ofstream out(csv);
    out << "t_s,rss_kib,hwm_kib,anon_kib,file_kib,shmem_kib,cpu_s,threads\n";
    for (const auto& s : samples) {
      out << s.t_s << ',' << s.rss_kib << ',' << s.hwm_kib << ',' << s.anon_kib << ',' << s.file_kib
          << ',' << s.shmem_kib << ',' << s.cpu_s << ',' << s.threads << '\n';
    }
    for (const auto& ph : phases) {
      out << "# " << ph.name << " from t_s " << ph.before.t_s << " to " << ph.after.t_s << '\n';
    }
    if (!out) return fail("cannot write " + csv);
  }
  std::int64_t max_rss = 0;
  for (const auto& s : samples) max_rss = std::max(max_rss, s.rss_kib);
  auto mib = [](std::int64_t kib) { return static_cast<double>(kib) / 1024.0; };
  std::printf(
      "\ncellbenchd (pid %d, %d threads, simulated KRC/tracker/PLC in process), time "
      "scale %g, %zu /proc samples every %d ms:\n\n",
      static_cast<int>(pid), end.threads, time_scale, samples.size(), sample_ms);
  auto row = [&](const char* point, const bench::ProcSample& s) {
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f |\n", point, mib(s.rss_kib), mib(s.anon_kib),
                mib(s.file_kib), mib(s.shmem_kib));
  };
  std::printf("| point | VmRSS MiB | RssAnon | RssFile | RssShmem |\n|---|---:|---:|---:|---:|\n");
  row("start (devices connected)", start);
  if (!set_calibration) row("after calibration", after_cal);
  if (pose) row("after pose test", pose->after);
  if (drift) row("after drift run", drift->after);
  std::printf("| max sampled (VmHWM) | %.1f (%.1f) | | | |\n\n", mib(max_rss), mib(end.hwm_kib));

  std::printf(
      "| phase | wall s | simulated h | CPU s | CPU s per simulated h | cores |\n"
      "|---|---:|---:|---:|---:|---:|\n");
  for (const auto& ph : phases) {
    const double cpu = ph.after.cpu_s - ph.before.cpu_s;
    std::printf("| %s | %.1f | %.3f | %.1f | %.0f | %.2f |\n", ph.name.c_str(), ph.wall_s, ph.sim_h,
                cpu, ph.sim_h > 0 ? cpu / ph.sim_h : 0.0, ph.wall_s > 0 ? cpu / ph.wall_s : 0.0);
  }
  if (drift) {
    const double t0 = drift->before.t_s, t1 = drift->after.t_s;
    const double to_sim_h = 3600.0 / time_scale;  // host s per simulated h
    const double all = rss_slope_kib_per_s(samples, t0, t1) * to_sim_h;
    const double half = rss_slope_kib_per_s(samples, (t0 + t1) / 2, t1) * to_sim_h;
    // The robot and tracker ports keep 60 s (host) of history from the daemon's start: RSS
    // rises until it is full (RSI states at 250 Hz x time scale), so growth is judged after.
    const double full_t = std::max(t0, 75.0);
    const double full = rss_slope_kib_per_s(samples, full_t, t1) * to_sim_h;
    std::printf(
        "\nRSS slope over the drift run: %.1f KiB per simulated h (whole run), %.1f KiB "
        "per simulated h (second half), %.1f KiB per simulated h (from %.0f s after the "
        "daemon's start, the 60 s histories full); RSS %+.1f MiB from its start to its "
        "end\n",
        all, half, full, full_t, mib(drift->after.rss_kib - drift->before.rss_kib));
  }
  if (pose) {
    std::printf(
        "\npose test (%d cycles x 5 poses) wall time, test.start -> done: %.1f s at time "
        "scale %g\n",
        pose_cycles, pose->wall_s, time_scale);
  }
  std::printf("storage: %s\n", status.value("storage", json()).dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daemon_resources_bench: FAILED: %s\n", e.what());
    return 1;
  }
}
