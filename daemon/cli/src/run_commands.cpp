#include "cellbench/cli/run_commands.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/daemon_connection.hpp"
#include "cellbench/cli/progress_display.hpp"
#include "cellbench/cli/run_report.hpp"

namespace cellbench::cli {
namespace {

using daemon::ControlClient;
using daemon::ControlClientError;
using nlohmann::json;
using namespace std::chrono_literals;

constexpr int kExitRunFailed = 1;   ///< the followed run ended aborted, failed or interrupted
constexpr int kExitDetached = 130;  ///< Ctrl-C: stopped following, the run continues

const std::vector<std::string> kCalibrationKinds{"base", "tool", "joint", "validate"};
const std::vector<std::string> kTests{"pose", "multidirectional", "distance", "stabilisation",
                                      "path", "corner",           "velocity", "posing_time",
                                      "drift"};

bool terminal(const std::string& state) {
  return state == "done" || state == "aborted" || state == "failed" || state == "interrupted";
}

/// While alive, SIGINT is blocked for this (single-threaded) process and readable from fd();
/// the destructor drops a pending SIGINT and restores the signal mask.
class SigintWatch {
 public:
  SigintWatch() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    if (sigprocmask(SIG_BLOCK, &set, &old_) != 0) return;
    blocked_ = true;
    fd_ = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
  }
  SigintWatch(const SigintWatch&) = delete;
  SigintWatch& operator=(const SigintWatch&) = delete;
  ~SigintWatch() {
    if (fd_ >= 0) {
      signalfd_siginfo info{};
      while (::read(fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
      }
      ::close(fd_);
    }
    if (blocked_) sigprocmask(SIG_SETMASK, &old_, nullptr);
  }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  sigset_t old_{};
  bool blocked_ = false;
  int fd_ = -1;
};

enum class ProgressMode { kAuto, kBar, kLines };

struct FollowOptions {
  std::string progress = "auto";
};

int terminal_width() {
  winsize ws{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

/// Shows the run's progress until a `state` notification ends it (or `runs.get` finds it ended,
/// should a notification be lost), or until Ctrl-C detaches. The client must already be
/// subscribed to state and progress.
int follow_run(CommandContext& ctx, ControlClient& client, std::int64_t run_id,
               const FollowOptions& fo) {
  const bool real_stderr = &ctx.err == &std::cerr;
  bool tty = real_stderr && ::isatty(STDERR_FILENO) == 1;
  if (fo.progress == "bar") tty = true;
  if (fo.progress == "lines") tty = false;
  ProgressDisplay display(ctx.err, run_id, tty, real_stderr ? terminal_width() : 80);
  const SigintWatch sigint;

  std::string final_state;
  std::string final_reason;
  const auto handle = [&](const std::string& line) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("params") || !j["params"].is_object()) return;
    const json& p = j["params"];
    if (p.value("run_id", std::int64_t{0}) != run_id) return;
    const std::string method = j.value("method", "");
    if (method == "progress") {
      display.progress(p);
    } else if (method == "state") {
      display.state(p);
      const std::string to = p.value("to", "");
      if (terminal(to)) {
        final_state = to;
        final_reason = p.value("reason", "");
      }
    }
  };

  auto last_check = std::chrono::steady_clock::now();
  while (final_state.empty()) {
    // Lines already received first; then wait for the socket or Ctrl-C.
    while (final_state.empty()) {
      const auto n = client.next_notification(0ms);
      if (!n) break;
      handle(*n);
    }
    if (!final_state.empty()) break;
    if (client.eof()) {
      display.finish();
      throw ControlClientError("cellbenchd closed the connection while run #" +
                               std::to_string(run_id) + " was followed");
    }
    std::array<pollfd, 2> fds{pollfd{client.fd(), POLLIN, 0}, pollfd{sigint.fd(), POLLIN, 0}};
    const int r = ::poll(fds.data(), sigint.fd() >= 0 ? 2 : 1, 1000);
    if (r > 0 && (fds[1].revents & POLLIN) != 0) {
      display.finish();
      ctx.err << "detached from run #" << run_id
              << "; it keeps running in cellbenchd (see 'cellbench status', stop it with "
                 "'cellbench abort "
              << run_id << "')\n";
      return kExitDetached;
    }
    if (r > 0 && (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
      if (const auto n = client.next_notification(50ms)) handle(*n);
      continue;
    }
    // Quiet for a while: make sure the run has not ended unseen.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check >= 5s) {
      last_check = now;
      const json run = rpc_call(client, "runs.get", json{{"id", run_id}});
      const std::string state = run.value("state", "");
      if (terminal(state)) {
        final_state = state;
        final_reason = run.value("note", "");
        display.note("run #" + std::to_string(run_id) + " ended " + state +
                     (final_reason.empty() ? "" : " (" + final_reason + ")"));
      }
    }
  }
  display.finish();
  if (final_state == "done") {
    ctx.out << "run #" << run_id << " done; see 'cellbench results " << run_id << "'\n";
    return kExitOk;
  }
  ctx.out << "run #" << run_id << " " << final_state
          << (final_reason.empty() ? "" : ": " + final_reason) << "\n";
  return kExitRunFailed;
}

/// Starts a run with `method` and follows it unless `no_wait`.
int start_run(CommandContext& ctx, const DaemonConnection& conn, const std::string& method,
              const json& params, const std::string& what, bool no_wait, const FollowOptions& fo) {
  auto client = conn.connect();
  // Subscribe before starting, so not a single notification of the new run is missed.
  if (!no_wait) rpc_call(client, "subscribe", json{{"topics", {"state", "progress"}}});
  const json r = rpc_call(client, method, params);
  const std::int64_t run_id = r.at("run_id").get<std::int64_t>();
  ctx.out << "run #" << run_id << " started: " << what << "\n";
  ctx.out.flush();
  if (no_wait) return kExitOk;
  return follow_run(ctx, client, run_id, fo);
}

void add_follow_options(CLI::App& cmd, bool& no_wait, FollowOptions& fo) {
  cmd.add_flag("--no-wait", no_wait, "print the run id and return at once");
  cmd.add_option("--progress", fo.progress,
                 "progress display on stderr: auto (a bar on a terminal, lines otherwise), "
                 "bar, lines")
      ->check(CLI::IsMember({"auto", "bar", "lines"}));
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : "|") + e;
  return s;
}

}  // namespace

void add_run_commands(CLI::App& app, CommandContext& ctx) {
  // ------------------------------------------------------------------ calibrate
  struct CalibrateOptions {
    DaemonConnection conn;
    std::string kind;
    std::optional<int> poses;
    bool robust = false;
    std::optional<std::int64_t> seed;
    bool no_wait = false;
    FollowOptions follow;
  };
  auto co = std::make_shared<CalibrateOptions>();
  auto* cal =
      app.add_subcommand("calibrate", "run a calibration in cellbenchd (" +
                                          join(kCalibrationKinds) + ") and show its progress");
  cal->add_option("kind", co->kind, "what to calibrate: " + join(kCalibrationKinds))
      ->required()
      ->check(CLI::IsMember(kCalibrationKinds));
  cal->add_option("--poses", co->poses, "number of calibration poses (default: the daemon's)")
      ->check(CLI::Range(6, 1000));
  cal->add_flag("--robust", co->robust, "robust (outlier-resistant) solve");
  cal->add_option("--seed", co->seed, "seed of the generated pose set");
  add_follow_options(*cal, co->no_wait, co->follow);
  co->conn.add_options(*cal);
  cal->callback([&ctx, co] {
    ctx.action = [&ctx, co] {
      return run_guarded(ctx, [&] {
        json params{{"kind", co->kind}};
        if (co->poses) params["poses"] = *co->poses;
        if (co->robust) params["robust"] = true;
        if (co->seed) params["seed"] = *co->seed;
        return start_run(ctx, co->conn, "calibrate", params, "calibrate " + co->kind, co->no_wait,
                         co->follow);
      });
    };
  });

  // ------------------------------------------------------------------ test
  struct TestOptions {
    DaemonConnection conn;
    std::string test;
    std::optional<int> cycles;
    std::optional<double> velocity;
    std::optional<double> duration;
    std::optional<double> load;
    std::optional<int> warm_up;
    bool no_wait = false;
    FollowOptions follow;
  };
  auto to = std::make_shared<TestOptions>();
  auto* test =
      app.add_subcommand("test", "run an ISO 9283 test in cellbenchd and show its progress");
  test->add_option("name", to->test, "the test: " + join(kTests))
      ->required()
      ->check(CLI::IsMember(kTests));
  test->add_option("--cycles", to->cycles, "measurement cycles")->check(CLI::Range(1, 100000));
  test->add_option("--velocity", to->velocity, "velocity in percent of the rated velocity")
      ->check(CLI::Range(0.1, 100.0));
  test->add_option("--duration", to->duration, "duration in seconds (drift test)")
      ->check(CLI::PositiveNumber);
  test->add_option("--load", to->load, "load in percent of the rated load (recorded)")
      ->check(CLI::Range(0.0, 100.0));
  test->add_option("--warm-up", to->warm_up, "unmeasured warm-up cycles before measuring")
      ->check(CLI::Range(0, 1000));
  add_follow_options(*test, to->no_wait, to->follow);
  to->conn.add_options(*test);
  test->callback([&ctx, to] {
    ctx.action = [&ctx, to] {
      return run_guarded(ctx, [&] {
        json params{{"test", to->test}};
        if (to->cycles) params["cycles"] = *to->cycles;
        if (to->velocity) params["velocity_percent"] = *to->velocity;
        if (to->duration) params["duration_s"] = *to->duration;
        if (to->load) params["load_percent"] = *to->load;
        if (to->warm_up) params["warm_up_cycles"] = *to->warm_up;
        return start_run(ctx, to->conn, "test.start", params, "test " + to->test, to->no_wait,
                         to->follow);
      });
    };
  });

  // ------------------------------------------------------------------ pause / resume / abort
  struct ControlOptions {
    DaemonConnection conn;
    std::optional<std::int64_t> run;
    std::string reason;
  };
  const auto control = [&](const std::string& name, const std::string& method,
                           const std::string& help) {
    auto o = std::make_shared<ControlOptions>();
    auto* cmd = app.add_subcommand(name, help);
    cmd->add_option("run", o->run, "the run id (default: the active run)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--reason", o->reason, "why (stored with the run's history)");
    o->conn.add_options(*cmd);
    cmd->callback([&ctx, o, method] {
      ctx.action = [&ctx, o, method] {
        return run_guarded(ctx, [&] {
          auto client = o->conn.connect();
          json params = json::object();
          if (o->run) params["id"] = *o->run;
          if (!o->reason.empty()) params["reason"] = o->reason;
          const json r = rpc_call(client, method, params);
          ctx.out << "run #" << r.value("id", 0) << ": " << r.value("from", "") << " -> "
                  << r.value("state", "") << "\n";
          return static_cast<int>(kExitOk);
        });
      };
    });
  };
  control("pause", "run.pause", "hold the active run (resumable)");
  control("resume", "run.resume", "continue the paused run");
  control("abort", "run.abort", "stop the active run");

  // ------------------------------------------------------------------ results
  struct ResultsOptions {
    DaemonConnection conn;
    std::int64_t run = 0;
    bool json_out = false;
  };
  auto ro = std::make_shared<ResultsOptions>();
  auto* results = app.add_subcommand("results", "show the stored results of a run");
  results->add_option("run", ro->run, "the run id")->required()->check(CLI::PositiveNumber);
  results->add_flag("--json", ro->json_out, "print the run (runs.get) as one JSON object");
  ro->conn.add_options(*results);
  results->callback([&ctx, ro] {
    ctx.action = [&ctx, ro] {
      return run_guarded(ctx, [&] {
        auto client = ro->conn.connect();
        const json run = rpc_call(client, "runs.get", json{{"id", ro->run}});
        if (ro->json_out) {
          ctx.out << run.dump() << "\n";
        } else {
          print_run_report(ctx.out, run);
        }
        return static_cast<int>(kExitOk);
      });
    };
  });

  // ------------------------------------------------------------------ export
  struct ExportOptions {
    DaemonConnection conn;
    std::int64_t run = 0;
    std::string dir;
    bool json_out = false;
  };
  auto eo = std::make_shared<ExportOptions>();
  auto* exp = app.add_subcommand(
      "export", "have cellbenchd write a run's pose data, samples, results and calibration files");
  exp->add_option("run", eo->run, "the run id")->required()->check(CLI::PositiveNumber);
  exp->add_option("dir", eo->dir,
                  "directory to write into (created; relative to the current directory; "
                  "written by the daemon, so it must be able to write there)")
      ->required();
  exp->add_flag("--json", eo->json_out, "print the runs.export answer as JSON");
  eo->conn.add_options(*exp);
  exp->callback([&ctx, eo] {
    ctx.action = [&ctx, eo] {
      return run_guarded(ctx, [&] {
        // The daemon has its own working directory: send an absolute path.
        const std::string dir = std::filesystem::absolute(eo->dir).lexically_normal().string();
        auto client = eo->conn.connect();
        const json r = rpc_result(client.call(
            "runs.export", json{{"id", eo->run}, {"dir", dir}}.dump(), std::chrono::minutes(10)));
        if (eo->json_out) {
          ctx.out << r.dump() << "\n";
          return static_cast<int>(kExitOk);
        }
        ctx.out << "run #" << eo->run << " exported to " << r.value("dir", dir) << "\n";
        for (const auto& f : r["files"]) {
          ctx.out << "  " << std::left << std::setw(22) << f.value("name", "") << std::right
                  << std::setw(10) << f.value("rows", std::int64_t{0}) << "\n";
        }
        return static_cast<int>(kExitOk);
      });
    };
  });
}

}  // namespace cellbench::cli
