// RSI reply latency of cellbenchd under load, against a minimal C UDP responder in the same run.
//
// This harness runs the simulated cell itself (a SimKrc with EKI server and an RSI sender that
// measures send -> kernel arrival of the reply, and the simulated NDI tracker observing it at
// --tracker-hz), starts the built cellbenchd as a child process configured as for a real cell
// (robot.rsi / robot.eki / tracker pointing at this process, sim.krc and sim.tracker absent, the
// simulated PLC kept), and, in the same run, a second RSI sender at the same 4 ms cycle against a
// minimal C responder (poll, recvfrom, strstr <IPOC>, strtoull, snprintf, sendto) in this process.
// While both senders run: --subscribers control-socket clients take every samples, metrics,
// progress and state notification, a calibration is set (calibration.set, the simulator's truth)
// and linear path tests run back to back. After --cycles cycles of each sender it prints, per
// responder, cycles / late / overruns / p50 / p99 / p99.9 / max and the ratios, and the daemon's
// own `status` robot.rsi section.
//
// Both senders run SCHED_FIFO 80 (as the simulated controller in bench_rsi_latency). The C
// responder runs SCHED_FIFO --c-fifo (default 70, the priority cellbenchd's RSI reply thread asks
// for; 0 = SCHED_OTHER). The second sender's ticks are offset by half a cycle from the first.
// The simulated devices' other threads (motion, EKI server, tracker) run SCHED_FIFO --sim-fifo
// (60): they stand in for separate machines, and the RSI sender takes the motion thread's mutex
// for every datagram, so a starved motion thread would show up as late cycles of the daemon.
// A path test paused by the daemon and not resumed by it within 5 s (an interlock opening) is
// resumed through run.resume and counted.
//
// Exit status: 0 goals met, 2 run completed but a goal missed (late cycles, or p99.9 ratio above
// 1.5), 1 failure (the daemon died or exited non-zero, a path test failed, a subscriber was
// dropped, a timeout).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "c_rsi_responder.hpp"
#include "cellbench/cell/sim_cell_host.hpp"
#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/sim_cell/krc_truth_adapter.hpp"
#include "cellbench/sim_krc/rsi_sender.hpp"
#include "cellbench/sim_krc/sim_krc.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"
#include "cellbench/test/daemon_process.hpp"
#include "cellbench/test/rpc_connection.hpp"
#include "harness_support.hpp"

namespace {

using namespace cellbench;
using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// The reference responder (bench/support/c_rsi_responder.hpp) with a real-time priority.
class CResponder {
 public:
  explicit CResponder(int fifo_priority)
      : sched_error_(bench::set_fifo(responder_.native_handle(), fifo_priority)) {}
  [[nodiscard]] std::uint16_t port() const { return responder_.port(); }
  [[nodiscard]] const std::string& sched_error() const { return sched_error_; }

 private:
  bench::CRsiResponder responder_;
  std::string sched_error_;
};

/// The simulated KRC and tracker of the cell, in this process.
struct HarnessCell {
  std::shared_ptr<sim_krc::SimKrc> krc;
  std::shared_ptr<sim_cell::KrcTruthAdapter> adapter;
  std::unique_ptr<sim_tracker::TrackerSimServer> tracker;

  void start(const cell::SimCellSettings& s) {
    krc = std::make_shared<sim_krc::SimKrc>(s.krc);
    krc->start();
    adapter = std::make_shared<sim_cell::KrcTruthAdapter>(krc);
    tracker = std::make_unique<sim_tracker::TrackerSimServer>(
        s.tracker, adapter, sim_tracker::TrackerSimServer::Link::kTcp, s.tracker_tcp_port,
        adapter->clock());
    tracker->start();
  }
  void stop() {
    if (tracker) tracker->stop();  // first: its thread reads the KRC's truth
    if (krc) krc->stop();
  }
  ~HarnessCell() { stop(); }
};

struct Figures {
  sim_krc::RsiSenderCounters counters;
  kuka::LatencyPercentiles latency;
};

void print_row(const std::string& name, const Figures& f) {
  // lost: cycles whose reply was never seen (none within about one cycle after the next tick).
  const std::uint64_t lost =
      f.counters.sent > f.latency.count ? f.counters.sent - f.latency.count : 0;
  std::printf(
      "| %-22s | %8llu | %6llu | %9llu | %6llu | %8llu | %7.1f | %7.1f | %7.1f | %7.1f |\n",
      name.c_str(), static_cast<unsigned long long>(f.counters.sent),
      static_cast<unsigned long long>(f.counters.late),
      static_cast<unsigned long long>(f.counters.late_sent_on_time),
      static_cast<unsigned long long>(lost),
              static_cast<unsigned long long>(f.counters.overruns), f.latency.p50_us,
              f.latency.p99_us, f.latency.p999_us, f.latency.max_us);
}

double ratio(double a, double b) { return b > 0.0 ? a / b : 0.0; }

int run(int argc, char** argv) {
  CLI::App app{"cellbenchd RSI reply latency under load vs a minimal C responder (same run)"};
  std::uint64_t cycles = 100000;
  std::string daemon_binary = CELLBENCHD;
  std::string sim_json = CELLBENCH_SIM_JSON;
  double tracker_hz = 400.0;
  int subscribers = 4;
  int c_fifo = 70;
  int sim_fifo = 60;
  bool keep = false;
  double max_ratio = 1.5;
  double report_s = 30.0;
  app.add_option("--cycles", cycles, "RSI cycles per responder (4 ms each)")->capture_default_str();
  app.add_option("--cellbenchd", daemon_binary, "the daemon binary")->capture_default_str();
  app.add_option("--sim-json", sim_json, "base configuration")->capture_default_str();
  app.add_option("--tracker-hz", tracker_hz, "tracker.frame_rate_hz")->capture_default_str();
  app.add_option("--subscribers", subscribers, "control clients taking samples+metrics")
      ->capture_default_str();
  app.add_option("--c-fifo", c_fifo, "SCHED_FIFO priority of the C responder (0: SCHED_OTHER)")
      ->capture_default_str();
  app.add_option("--sim-fifo", sim_fifo,
                 "SCHED_FIFO priority of the simulated KRC's motion thread, EKI server and the "
                 "simulated tracker (0: SCHED_OTHER)")
      ->capture_default_str();
  app.add_option("--max-ratio", max_ratio, "goal: daemon p99.9 / C p99.9")->capture_default_str();
  app.add_option("--report-s", report_s, "progress line every this many seconds")
      ->capture_default_str();
  app.add_flag("--keep", keep, "keep the scratch directory (config, database, daemon log)");
  CLI11_PARSE(app, argc, argv);

  bench::ScratchDir dir("cell_load", keep);
  const std::uint16_t rsi_port = bench::free_loopback_port(SOCK_DGRAM);
  const std::uint16_t eki_port = bench::free_loopback_port(SOCK_STREAM);
  const std::uint16_t tracker_port = bench::free_loopback_port(SOCK_STREAM);

  // The harness's simulated cell: config/sim.json at time scale 1 with the tracker rate set.
  const json cell_doc = test::DaemonProcess::sim_config(
      sim_json, {{"robot", {{"eki", {{"port", eki_port}}}}},
                 {"tracker", {{"port", tracker_port}, {"frame_rate_hz", tracker_hz}}},
                 {"sim", {{"time_scale", 1.0}}}});
  const daemon::Config cell_config = daemon::parse_config(cell_doc.dump(), "harness", dir.path());
  cell::SimCellSettings cell_settings = cell::SimCellSettings::from_config(cell_config, rsi_port);
  cell_settings.krc.rsi.realtime = true;           // SCHED_FIFO 80, as bench_rsi_latency
  cell_settings.krc.rsi.timeout_cycles = 1 << 30;  // count late cycles, never RSITimeout
  cell_settings.krc.rsi.ethernet.ip_number = "127.0.0.1";

  // The daemon: a "real" cell whose robot and tracker are this process; the PLC stays simulated.
  json daemon_doc = test::DaemonProcess::sim_config(
      sim_json, {{"robot",
                  {{"rsi", {{"bind", "127.0.0.1"}, {"port", rsi_port}}},
                   {"eki", {{"host", "127.0.0.1"}, {"port", eki_port}}}}},
                 {"tracker", {{"port", tracker_port}, {"frame_rate_hz", tracker_hz}}},
                 {"sim", {{"krc", nullptr}, {"tracker", nullptr}, {"truth", nullptr}}}});
  test::DaemonProcess daemon(daemon_binary, dir.path() / "daemon", daemon_doc);
  const json calibration = bench::true_calibration(cell_doc);

  int exit_code = 0;
  auto fail = [&](const std::string& why) {
    std::fprintf(stderr, "cell_load_bench: FAILED: %s\n---- cellbenchd log (end) ----\n%s\n",
                 why.c_str(), daemon.log(6000).c_str());
    dir.keep();
    std::fprintf(stderr, "scratch directory kept: %s\n", dir.path().c_str());
    return 1;
  };

  std::printf(
      "cell_load_bench: %llu cycles per responder, tracker %.0f Hz, %d subscribers, "
      "C responder %s, dir %s\n",
      static_cast<unsigned long long>(cycles), tracker_hz, subscribers,
      c_fifo > 0 ? ("SCHED_FIFO " + std::to_string(c_fifo)).c_str() : "SCHED_OTHER",
      dir.path().c_str());
  std::fflush(stdout);

  daemon.start();
  std::unique_ptr<test::RpcConnection> control;
  try {
    control = daemon.connect(60s);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  control->subscribe({"state"});
  std::vector<std::unique_ptr<test::RpcConnection>> subs;
  for (int i = 0; i < subscribers; ++i) {
    subs.push_back(std::make_unique<test::RpcConnection>(daemon.socket_path()));
    subs.back()->subscribe({"samples", "metrics", "progress", "state"});
  }
  control->result("calibration.set", calibration);

  // The devices come up: the daemon reconnects EKI and the tracker with its backoff.
  // The simulated devices stand in for a controller and a tracker of their own: their threads
  // (created now, inheriting this thread's policy) run SCHED_FIFO so that a starved motion thread
  // (the RSI sender takes its mutex for every datagram) is not counted as a late reply.
  const std::string sim_sched_error = bench::set_fifo(::pthread_self(), sim_fifo);
  if (!sim_sched_error.empty()) {
    std::printf("simulated devices: SCHED_FIFO %d not permitted (%s)\n", sim_fifo,
                sim_sched_error.c_str());
  }
  HarnessCell cell;
  cell.start(cell_settings);
  if (sim_fifo > 0) {
    const sched_param other{};
    ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &other);
  }
  CResponder c_responder(c_fifo);
  if (!c_responder.sched_error().empty()) {
    std::printf("C responder: SCHED_FIFO %d not permitted (%s); runs SCHED_OTHER\n", c_fifo,
                c_responder.sched_error().c_str());
  }
  // The reference sender: same configuration, ticks half a cycle after the cell's.
  sim_krc::RsiSenderConfig c_cfg = cell_settings.krc.rsi;
  c_cfg.ethernet.port = c_responder.port();
  {
    const double t = cell.krc->clock().now_s();
    const double cycle_s = c_cfg.cycle_ms * 1e-3;
    std::this_thread::sleep_until(
        cell.krc->clock().to_steady((std::floor(t / cycle_s) + 1.5) * cycle_s));
  }
  const sim_krc::SimClock c_clock(1.0);
  sim_krc::RsiSender c_sender(c_cfg, c_clock, [](double) { return sim_krc::RsiRobotSample{}; });
  c_sender.start();
  sim_krc::RsiSender* cell_sender = cell.krc->rsi();
  if (cell_sender == nullptr) return fail("the simulated KRC has no RSI sender");

  const auto t_start = Clock::now();
  const auto budget =
      std::chrono::duration<double>(static_cast<double>(cycles) * 0.004 * 1.5 + 120);
  std::int64_t run_id = 0;
  int paths_done = 0;
  Clock::time_point paused_since{};
  bool resume_sent = false;
  int pauses = 0, operator_resumes = 0;
  std::map<std::string, int> pause_reasons;
  auto last_report = t_start;
  for (;;) {
    if (!daemon.running()) return fail("cellbenchd exited during the measurement");
    if (Clock::now() - t_start > budget) return fail("timeout: the senders did not finish");
    for (std::size_t i = 0; i < subs.size(); ++i) {
      if (subs[i]->closed()) return fail("subscriber " + std::to_string(i) + " was dropped");
    }
    const auto a = cell_sender->counters();
    const auto b = c_sender.counters();
    if (a.sent >= cycles && b.sent >= cycles) break;
    if (Clock::now() - last_report > std::chrono::duration<double>(report_s)) {
      last_report = Clock::now();
      std::printf("  %5.0f s: daemon %llu cycles (%llu late), C %llu (%llu late), %d path tests\n",
                  std::chrono::duration<double>(last_report - t_start).count(),
                  static_cast<unsigned long long>(a.sent), static_cast<unsigned long long>(a.late),
                  static_cast<unsigned long long>(b.sent), static_cast<unsigned long long>(b.late),
                  paths_done);
      std::fflush(stdout);
    }
    if (run_id == 0) {
      const json r = control->call("test.start", {{"test", "path"}});
      if (r.contains("result")) {
        run_id = r["result"]["run_id"].get<std::int64_t>();
      } else if (r["error"].value("code", 0) != -32012) {  // busy: still storing the last one
        return fail("test.start: " + r.dump());
      }
      std::this_thread::sleep_for(50ms);
      continue;
    }
    const auto n = control->wait_notification(
        [&](const json& m) {
          return m.value("method", "") == "state" &&
                 m["params"].value("run_id", std::int64_t{-1}) == run_id;
        },
        50ms);
    if (!n) {
      if (paused_since != Clock::time_point{} && Clock::now() - paused_since > 60s) {
        return fail("path test " + std::to_string(run_id) + " stayed paused for 60 s");
      }
      // A pause the daemon does not lift itself (an interlock opening: the PLC poll timed out)
      // is resumed after 5 s, as an operator would, and counted.
      if (paused_since != Clock::time_point{} && !resume_sent && Clock::now() - paused_since > 5s) {
        const json r = control->call("run.resume", {{"reason", "benchmark harness"}});
        resume_sent = true;
        if (r.contains("result")) ++operator_resumes;
      }
      continue;
    }
    const json p = n->message["params"];
    const std::string to = p.value("to", "");
    paused_since = to == "paused" ? Clock::now() : Clock::time_point{};
    resume_sent = false;
    if (to == "paused") {
      ++pauses;
      pause_reasons[p.value("reason", "?").substr(0, 60)]++;
    }
    if (to == "done") {
      ++paths_done;
      run_id = 0;
    } else if (bench::is_terminal(to)) {
      return fail("path test " + std::to_string(run_id) + " ended " + p.dump());
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  const json status = control->result("status");
  if (run_id != 0) control->call("run.abort", {{"reason", "benchmark finished"}});

  c_sender.stop();
  cell.krc->rsi()->stop();
  const Figures daemon_fig{cell_sender->counters(), cell_sender->reply_latency()};
  const Figures c_fig{c_sender.counters(), c_sender.reply_latency()};

  std::map<std::string, std::uint64_t> topics;
  for (const auto& s : subs) {
    for (const auto& n : s->history()) ++topics[n.message.value("method", "?")];
  }
  subs.clear();
  control.reset();
  cell.stop();
  const auto exit_status = daemon.terminate(60s);

  std::printf(
      "\nRSI reply latency, send -> kernel arrival of the reply at the simulated KRC "
      "(us), %.0f s, %d path tests done:\n\n",
      wall_s, paths_done);
  std::printf("| %-22s | %8s | %6s | %9s | %6s | %8s | %7s | %7s | %7s | %7s |\n", "responder",
              "cycles", "late", "sent ok", "lost", "overruns", "p50", "p99", "p99.9", "max");
  std::printf("|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|\n", std::string(24, '-').c_str(),
              std::string(10, '-').c_str(), std::string(8, '-').c_str(),
              std::string(11, '-').c_str(),
              std::string(8, '-').c_str(), std::string(10, '-').c_str(),
              std::string(9, '-').c_str(), std::string(9, '-').c_str(), std::string(9, '-').c_str(),
              std::string(9, '-').c_str());
  print_row("cellbenchd (RsiLink)", daemon_fig);
  print_row("minimal C responder", c_fig);
  const double r999 = ratio(daemon_fig.latency.p999_us, c_fig.latency.p999_us);
  std::printf("| %-22s | %8s | %6s | %9s | %6s | %8s | %7.2f | %7.2f | %7.2f | %7.2f |\n",
              "ratio daemon / C", "", "", "", "", "",
              ratio(daemon_fig.latency.p50_us, c_fig.latency.p50_us),
              ratio(daemon_fig.latency.p99_us, c_fig.latency.p99_us), r999,
              ratio(daemon_fig.latency.max_us, c_fig.latency.max_us));
  std::printf(
      "\n(late: no matching reply before the next tick; sent ok: of those, the cycles whose "
      "datagram had been sent within a tenth of a cycle of its tick (not made late by a late "
      "send); lost: no reply seen at all, within about one more cycle; overruns: cycles the "
      "simulated KRC's own sender thread sent more than half a cycle late)\n");
  std::printf("daemon status robot.rsi: %s\n",
              status.value("robot", json::object()).value("rsi", json()).dump().c_str());
  std::printf("daemon status control: %s\n", status.value("control", json()).dump().c_str());
  std::printf("daemon status tracker: frame_rate_hz %s, counters %s\n",
              status["tracker"].value("frame_rate_hz", json()).dump().c_str(),
              status["tracker"].value("counters", json()).dump().c_str());
  std::printf("path-test pauses: %d (%d resumed by the harness after 5 s)\n", pauses,
              operator_resumes);
  for (const auto& [reason, count] : pause_reasons) {
    std::printf("  %dx %s\n", count, reason.c_str());
  }
  std::printf("notifications taken by %d subscribers:", subscribers);
  for (const auto& [topic, count] : topics) {
    std::printf(" %s %llu", topic.c_str(), static_cast<unsigned long long>(count));
  }
  std::printf("\n");

  if (!exit_status || *exit_status != 0) {
    return fail("cellbenchd did not exit cleanly on SIGTERM (" +
                (exit_status ? "status " + std::to_string(*exit_status) : std::string("timeout")) +
                ")");
  }
  if (topics["samples"] == 0) return fail("the subscribers got no samples notifications");
  if (paths_done == 0 && wall_s > 120.0) return fail("no path test completed in 120 s");
  const bool zero_late = daemon_fig.counters.late == 0;
  const bool within = r999 <= max_ratio;
  std::printf("goal zero late cycles: %s (%llu late)\n", zero_late ? "met" : "NOT MET",
              static_cast<unsigned long long>(daemon_fig.counters.late));
  std::printf("goal p99.9 within %.2fx of the C responder: %s (%.2f)\n", max_ratio,
              within ? "met" : "NOT MET", r999);
  if (!(zero_late && within)) exit_code = 2;
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cell_load_bench: FAILED: %s\n", e.what());
    return 1;
  }
}
