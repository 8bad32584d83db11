// `cellbench test`, `cellbench calibrate` and their progress display against a small scripted
// JSON-RPC server on a Unix socket: it answers test.start / calibrate and emits progress and state
// notifications as cellbenchd does (docs/api.md).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

extern char** environ;  // NOLINT: POSIX

namespace {

namespace fs = std::filesystem;
using cellbench::test::run_process;
using cellbench::test::TempDir;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kCli = CELLBENCH_CLI;
constexpr std::int64_t kRun = 42;

/// What the server does with one request: the lines to send back (response and notifications,
/// in order); `close` ends the connection after them.
struct Reply {
  std::vector<json> lines;
  bool close = false;
};
using Script = std::function<Reply(const json& request)>;

json response(const json& request, json result) {
  return json{{"jsonrpc", "2.0"}, {"id", request["id"]}, {"result", std::move(result)}};
}
json note(const std::string& method, json params) {
  return json{{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}};
}
json progress(std::int64_t run, int done, int total, json eta, json pose, int cycle, json dev,
              const std::string& phase) {
  return note("progress", json{{"run_id", run},
                               {"kind", "test.pose"},
                               {"phase", phase},
                               {"done", done},
                               {"total", total},
                               {"eta_s", std::move(eta)},
                               {"pose", std::move(pose)},
                               {"cycle", cycle},
                               {"latest_deviation_mm", std::move(dev)},
                               {"message", ""}});
}
json state(std::int64_t run, const std::string& from, const std::string& to,
           const std::string& reason = "") {
  return note(
      "state",
      json{{"run_id", run}, {"from", from}, {"to", to}, {"event", "x"}, {"reason", reason}});
}

/// A line-framed JSON-RPC server on a Unix socket, one connection at a time, on its own thread.
class ScriptedServer {
 public:
  ScriptedServer(std::string path, Script script)
      : path_(std::move(path)), script_(std::move(script)) {
    listen_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    EXPECT_EQ(::bind(listen_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    EXPECT_EQ(::listen(listen_, 4), 0);
    thread_ = std::thread([this] { serve(); });
  }
  ScriptedServer(const ScriptedServer&) = delete;
  ScriptedServer& operator=(const ScriptedServer&) = delete;
  ~ScriptedServer() {
    stop_ = true;
    thread_.join();
    ::close(listen_);
    ::unlink(path_.c_str());
  }

  /// Every request received so far.
  std::vector<json> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }
  std::vector<std::string> methods() const {
    std::vector<std::string> m;
    for (const auto& r : requests()) m.push_back(r.value("method", ""));
    return m;
  }
  /// The params of the first request of `method` (null if none).
  json params_of(const std::string& method) const {
    for (const auto& r : requests()) {
      if (r.value("method", "") == method) return r.value("params", json());
    }
    return nullptr;
  }
  /// Waits (60 s) until a request of `method` has been answered.
  bool wait_for(const std::string& method) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, 60s, [&] {
      for (const auto& r : answered_) {
        if (r == method) return true;
      }
      return false;
    });
  }

 private:
  void serve() {
    while (!stop_) {
      pollfd p{listen_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int fd = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) continue;
      talk(fd);
      ::close(fd);
    }
  }

  void talk(int fd) {
    std::string buffer;
    while (!stop_) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n <= 0) return;
      buffer.append(chunk, static_cast<std::size_t>(n));
      for (auto nl = buffer.find('\n'); nl != std::string::npos; nl = buffer.find('\n')) {
        const json request = json::parse(buffer.substr(0, nl));
        buffer.erase(0, nl + 1);
        {
          std::lock_guard lock(mutex_);
          requests_.push_back(request);
        }
        const Reply reply = script_(request);
        for (const auto& l : reply.lines) {
          const std::string text = l.dump() + "\n";
          if (::send(fd, text.data(), text.size(), MSG_NOSIGNAL) < 0) return;
        }
        {
          std::lock_guard lock(mutex_);
          answered_.push_back(request.value("method", ""));
        }
        cv_.notify_all();
        if (reply.close) return;
      }
    }
  }

  std::string path_;
  Script script_;
  int listen_ = -1;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<json> requests_;
  std::vector<std::string> answered_;
  std::thread thread_;
};

/// A pose-test run of four measurements that ends in `end_state`; progress of another run is
/// mixed in and must be ignored.
Script four_measurements(const std::string& start_method, const std::string& end_state,
                         const std::string& reason = "") {
  return [=](const json& req) -> Reply {
    const std::string m = req.value("method", "");
    if (m == "subscribe") return {{response(req, json{{"topics", {"progress", "state"}}})}};
    if (m == start_method) {
      Reply r;
      r.lines.push_back(response(req, json{{"run_id", kRun}}));
      r.lines.push_back(state(kRun, "connecting", "moving"));
      r.lines.push_back(progress(41, 7, 9, 1.0, "P9", 9, 7.777, "measuring"));
      const std::vector<std::string> poses{"P1", "P2", "P3", "P4"};
      for (int k = 1; k <= 4; ++k) {
        r.lines.push_back(
            progress(kRun, k - 1, 4, 30.0 * (5 - k), poses[k - 1], 1, json(nullptr), "moving"));
        if (k == 3) {
          r.lines.push_back(state(kRun, "moving", "paused", "tracker link lost"));
          r.lines.push_back(state(kRun, "paused", "moving", "link back"));
        }
        r.lines.push_back(
            progress(kRun, k, 4, 30.0 * (4 - k), poses[k - 1], 1, 0.0125 * k, "measuring"));
      }
      r.lines.push_back(state(kRun, "measuring", end_state, reason));
      return r;
    }
    return {{json{{"jsonrpc", "2.0"},
                  {"id", req["id"]},
                  {"error", {{"code", -32601}, {"message", "Method not found: " + m}}}}}};
  };
}

class RunProgressCli : public ::testing::Test {
 protected:
  [[nodiscard]] std::string socket() const { return (tmp_.path() / "s.sock").string(); }
  TempDir tmp_{"cb_progress"};
};

TEST_F(RunProgressCli, TestSendsItsParamsAndPrintsProgressLines) {
  ScriptedServer server(socket(), four_measurements("test.start", "done"));
  const auto r =
      run_process({kCli, "test", "pose", "--cycles", "3", "--velocity", "50", "--duration", "12.5",
                   "--load", "0", "--warm-up", "2", "--socket", socket()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Subscribed before starting, so no notification of the new run can be missed.
  const auto methods = server.methods();
  ASSERT_GE(methods.size(), 2U);
  EXPECT_EQ(methods[0], "subscribe");
  EXPECT_EQ(methods[1], "test.start");
  EXPECT_EQ(server.params_of("test.start"), (json{{"test", "pose"},
                                                  {"cycles", 3},
                                                  {"velocity_percent", 50.0},
                                                  {"duration_s", 12.5},
                                                  {"load_percent", 0.0},
                                                  {"warm_up_cycles", 2}}));
  const auto topics = server.params_of("subscribe")["topics"];
  EXPECT_NE(std::find(topics.begin(), topics.end(), "progress"), topics.end());
  EXPECT_NE(std::find(topics.begin(), topics.end(), "state"), topics.end());

  EXPECT_NE(r.out.find("run #42 started: test pose"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run #42 done; see 'cellbench results 42'"), std::string::npos) << r.out;
  // Not a terminal: plain lines, no carriage returns.
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run #42 0/4 (0%) ETA 2m00s P1 cycle 1 moving\n"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run #42 2/4 (50%) ETA 1m00s P2 cycle 1 deviation 0.0250 mm measuring\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run #42 4/4 (100%) ETA 0s P4 cycle 1 deviation 0.0500 mm measuring\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run #42: moving -> paused (tracker link lost)\n"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run #42: paused -> moving (link back)\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run #42: measuring -> done\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("P9"), std::string::npos) << "progress of run 41 shown: " << r.err;
  EXPECT_EQ(r.err.find("7.777"), std::string::npos) << r.err;
}

TEST_F(RunProgressCli, BarRedrawsOneLineInPlace) {
  ScriptedServer server(socket(), four_measurements("test.start", "done"));
  const auto r = run_process({kCli, "test", "pose", "--progress", "bar", "--socket", socket()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(server.params_of("test.start"), (json{{"test", "pose"}}));
  EXPECT_NE(r.err.find("\r[....................] 0/4 0%  ETA 2m00s  P1 c1  moving\x1b[K"),
            std::string::npos)
      << r.err;
  EXPECT_NE(
      r.err.find("\r[##########..........] 2/4 50%  ETA 1m00s  P2 c1  dev 0.0250 mm  measuring"
                 "\x1b[K"),
      std::string::npos)
      << r.err;
  // A state change is printed above the bar, which is then drawn again.
  EXPECT_NE(r.err.find("\r\x1b[Krun #42: moving -> paused (tracker link lost)\n\r["),
            std::string::npos)
      << r.err;
  // The final bar stays, the end follows on its own line.
  EXPECT_NE(r.err.find("] 4/4 100%  ETA 0s  P4 c1  dev 0.0500 mm  measuring\x1b[K\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run #42: measuring -> done\n"), std::string::npos) << r.err;
}

TEST_F(RunProgressCli, CalibrateSendsItsParamsAndAnAbortedRunExits1) {
  ScriptedServer server(socket(), four_measurements("calibrate", "aborted", "requested by unix"));
  const auto r = run_process({kCli, "calibrate", "base", "--poses", "12", "--robust", "--seed", "7",
                              "--socket", socket()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(server.params_of("calibrate"),
            (json{{"kind", "base"}, {"poses", 12}, {"robust", true}, {"seed", 7}}));
  EXPECT_NE(r.out.find("run #42 started: calibrate base"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run #42 aborted: requested by unix"), std::string::npos) << r.out;
}

TEST_F(RunProgressCli, FailedRunExits1AndUsageErrorsExit2) {
  {
    ScriptedServer server(socket(), four_measurements("calibrate", "failed", "no tracker"));
    const auto r = run_process({kCli, "calibrate", "validate", "--socket", socket()});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(server.params_of("calibrate"), (json{{"kind", "validate"}}));
    EXPECT_NE(r.out.find("run #42 failed: no tracker"), std::string::npos) << r.out;
  }
  EXPECT_EQ(run_process({kCli, "calibrate", "elbow", "--socket", socket()}).exit_code, 2);
  EXPECT_EQ(run_process({kCli, "test", "posee", "--socket", socket()}).exit_code, 2);
  EXPECT_EQ(run_process({kCli, "test", "pose", "--cycles", "0", "--socket", socket()}).exit_code,
            2);
}

TEST_F(RunProgressCli, NoWaitReturnsAtOnceWithoutSubscribing) {
  ScriptedServer server(socket(), four_measurements("test.start", "done"));
  const auto r =
      run_process({kCli, "test", "drift", "--duration", "60", "--no-wait", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "run #42 started: test drift\n");
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(server.methods(), std::vector<std::string>{"test.start"});
}

TEST_F(RunProgressCli, RefusedStartIsExit3WithTheDaemonsMessage) {
  ScriptedServer server(socket(), [](const json& req) -> Reply {
    if (req["method"] == "subscribe") return {{response(req, json{{"topics", {"state"}}})}};
    return {
        {json{{"jsonrpc", "2.0"},
              {"id", req["id"]},
              {"error", {{"code", -32013}, {"message", "no calibration: run calibrate first"}}}}}};
  });
  const auto r = run_process({kCli, "test", "pose", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("cellbenchd: no calibration: run calibrate first (code -32013)"),
            std::string::npos)
      << r.err;
}

TEST_F(RunProgressCli, LostConnectionIsExit69) {
  ScriptedServer server(socket(), [](const json& req) -> Reply {
    if (req["method"] == "subscribe") return {{response(req, json{{"topics", {"state"}}})}};
    return {{response(req, json{{"run_id", kRun}}),
             progress(kRun, 1, 10, 9.0, "P1", 1, 0.01, "measuring")},
            true};
  });
  const auto r = run_process({kCli, "test", "pose", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 69);
  EXPECT_NE(r.err.find("cellbenchd closed the connection while run #42 was followed"),
            std::string::npos)
      << r.err;
}

TEST_F(RunProgressCli, ALostStateNotificationIsCaughtByAskingForTheRun) {
  // The server never sends the final state; runs.get says the run is done.
  ScriptedServer server(socket(), [](const json& req) -> Reply {
    const std::string m = req["method"];
    if (m == "subscribe") return {{response(req, json{{"topics", {"state"}}})}};
    if (m == "runs.get") return {{response(req, json{{"id", kRun}, {"state", "done"}})}};
    return {{response(req, json{{"run_id", kRun}}),
             progress(kRun, 3, 3, 0.0, "P5", 1, 0.01, "measuring")}};
  });
  const auto r = run_process({kCli, "test", "pose", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(server.params_of("runs.get"), (json{{"id", kRun}}));
  EXPECT_NE(r.err.find("run #42 ended done"), std::string::npos) << r.err;
}

/// The CLI as a child with stdout/stderr in files, to signal it while it runs.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err)
      : out_(out), err_(err) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    EXPECT_EQ(posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] pid_t pid() const { return pid_; }
  /// The exit status (128 + signal if killed); waits at most 60 s (-1 then).
  int wait_exit() {
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(5ms);  // polling a condition, bounded by the deadline
    }
    return -1;
  }
  /// True once the child blocks SIGINT (the CLI follows a run and reads it from a signalfd).
  [[nodiscard]] bool blocks_sigint() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("SigBlk:", 0) == 0) {
        const auto mask = std::stoull(line.substr(7), nullptr, 16);
        return (mask & (1ULL << (SIGINT - 1))) != 0;
      }
    }
    return false;
  }
  [[nodiscard]] std::string err() const {
    std::ifstream in(err_);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  fs::path out_;
  fs::path err_;
  pid_t pid_ = -1;
};

TEST_F(RunProgressCli, CtrlCDetachesWithoutAbortingTheRun) {
  ScriptedServer server(socket(), [](const json& req) -> Reply {
    const std::string m = req["method"];
    if (m == "subscribe") return {{response(req, json{{"topics", {"state"}}})}};
    if (m == "runs.get") return {{response(req, json{{"id", kRun}, {"state", "measuring"}})}};
    return {{response(req, json{{"run_id", kRun}}),
             progress(kRun, 1, 30, 290.0, "P1", 1, 0.01, "measuring")}};
  });
  Child cli({kCli, "test", "pose", "--socket", socket()}, tmp_.path() / "out", tmp_.path() / "err");
  ASSERT_TRUE(server.wait_for("test.start"));
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!cli.blocks_sigint() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);  // polling a condition, bounded by the deadline
  }
  ASSERT_TRUE(cli.blocks_sigint());
  ASSERT_EQ(kill(cli.pid(), SIGINT), 0);
  EXPECT_EQ(cli.wait_exit(), 130);
  EXPECT_NE(cli.err().find("detached from run #42; it keeps running in cellbenchd"),
            std::string::npos)
      << cli.err();
  for (const auto& m : server.methods()) EXPECT_NE(m, "run.abort");
}

TEST_F(RunProgressCli, PauseResumeAbortSendTheRunAndReason) {
  ScriptedServer server(socket(), [](const json& req) -> Reply {
    return {{response(req, json{{"id", kRun}, {"from", "measuring"}, {"state", "paused"}})}};
  });
  auto r = run_process({kCli, "pause", "42", "--reason", "door open", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "run #42: measuring -> paused\n");
  EXPECT_EQ(server.params_of("run.pause"), (json{{"id", 42}, {"reason", "door open"}}));
  r = run_process({kCli, "abort", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(server.params_of("run.abort"), json::object());
  r = run_process({kCli, "resume", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(server.methods(), (std::vector<std::string>{"run.pause", "run.abort", "run.resume"}));
}

}  // namespace
