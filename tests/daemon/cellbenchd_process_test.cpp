// cellbenchd and the cellbench client as processes: --check, signals, and the CLI commands.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cellbench/daemon/control_client.hpp"
#include "cellbench/test/child_process.hpp"
#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"
#include "cellbench/test/wait_for_socket.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::test::run_process;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kDaemon = CELLBENCHD;
const std::string kCli = CELLBENCH_CLI;
const std::string kSim = std::string(CELLBENCH_CONFIG_DIR) + "/sim.json";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// cellbenchd started with arbitrary arguments (the harness's DaemonProcess always passes
/// --config/--state-dir/--socket; these tests also start it without them).
class Daemon {
 public:
  explicit Daemon(const std::vector<std::string>& args) : child_(argv(args), "") {}

  /// Waits (60 s deadline: a loaded machine) until the socket accepts connections.
  std::optional<cellbench::daemon::ControlClient> connect(const std::string& socket) {
    std::string why;
    if (!cellbench::test::wait_for_socket(socket, child_, 60s, &why)) {
      ADD_FAILURE() << socket << ": " << why;
      return std::nullopt;
    }
    return cellbench::daemon::ControlClient::connect_unix(socket);
  }

  /// Waits (60 s deadline) for the exit; returns the status as run_process reports it, or -1.
  int wait_exit() { return child_.wait_exit(60s).value_or(-1); }

  void signal(int sig) const { child_.signal(sig); }

 private:
  static std::vector<std::string> argv(const std::vector<std::string>& args) {
    std::vector<std::string> v{kDaemon};
    v.insert(v.end(), args.begin(), args.end());
    return v;
  }
  cellbench::test::ChildProcess child_;
};

class Cellbenchd : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return tmp_.write(name, text);
  }
  std::string socket() const { return (dir_ / "d.sock").string(); }
  cellbench::test::TempDir tmp_{"proc"};
  fs::path dir_ = tmp_.path();
};

TEST_F(Cellbenchd, CheckAcceptsTheShippedConfigs) {
  auto r = run_process({kDaemon, "--config", kSim, "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("configuration OK"), std::string::npos) << r.out;
  r = run_process(
      {kDaemon, "--config", std::string(CELLBENCH_CONFIG_DIR) + "/cell.example.json", "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_process({kDaemon, "--check"});  // the embedded default
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("<embedded sim.json>"), std::string::npos);
}

TEST_F(Cellbenchd, CheckExits78WithEveryErrorOnStderr) {
  json doc = json::parse(read_text(kSim));
  doc["robot"]["rsi"]["port"] = 70000;
  doc["tracker"]["tools"][0]["name"] = 5;
  doc["cube"]["sid_mm"] = 500;
  const std::string bad = write("bad.json", doc.dump(2));
  const auto r = run_process({kDaemon, "--config", bad, "--check"});
  EXPECT_EQ(r.exit_code, 78);
  EXPECT_NE(r.err.find(bad + ": robot.rsi.port: expected an integer in 0..65535, got 70000"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("tracker.tools[0].name: expected a string"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cube.sid_mm: unknown key"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 configuration error(s)"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  const auto syntax =
      run_process({kDaemon, "--config", write("syntax.json", "{\n\"daemon\": }"), "--check"});
  EXPECT_EQ(syntax.exit_code, 78);
  EXPECT_NE(syntax.err.find("invalid JSON at line 2"), std::string::npos) << syntax.err;

  const auto missing = run_process({kDaemon, "--config", (dir_ / "none.json").string(), "--check"});
  EXPECT_EQ(missing.exit_code, 78);
  EXPECT_NE(missing.err.find("cannot open the file"), std::string::npos) << missing.err;

  // Without --check a bad config also stops the daemon with 78, before it touches anything.
  const auto run = run_process({kDaemon, "--config", bad, "--state-dir", (dir_ / "s").string()});
  EXPECT_EQ(run.exit_code, 78);
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

TEST_F(Cellbenchd, BadUsageIsExit2) {
  EXPECT_EQ(run_process({kDaemon, "--frobnicate"}).exit_code, 2);
}

TEST_F(Cellbenchd, OverridesLetDaemonsRunSideBySideAndSignalsStopThem) {
  const std::string sock_a = (dir_ / "a.sock").string();
  const std::string sock_b = (dir_ / "b.sock").string();
  Daemon a({"--config", kSim, "--state-dir", (dir_ / "a").string(), "--socket", sock_a});
  Daemon b({"--state-dir", (dir_ / "b").string(), "--socket", sock_b});
  auto ca = a.connect(sock_a);
  auto cb = b.connect(sock_b);
  ASSERT_TRUE(ca && cb);
  const auto sa = json::parse(ca->call("status"));
  EXPECT_EQ(sa["result"]["state_dir"], (dir_ / "a").string());
  EXPECT_TRUE(fs::exists(dir_ / "a" / "cellbench.db"));
  EXPECT_TRUE(fs::exists(dir_ / "b" / "cellbench.db"));
  // A subscribed client does not hold the shutdown up; it sees the end of the stream.
  ASSERT_TRUE(
      json::parse(ca->call("subscribe", R"({"topics":["state","log"]})")).contains("result"));
  a.signal(SIGTERM);
  EXPECT_EQ(a.wait_exit(), 0);
  while (ca->read_line(5s)) {
  }
  EXPECT_TRUE(ca->eof());
  EXPECT_FALSE(fs::exists(sock_a));
  b.signal(SIGINT);
  EXPECT_EQ(b.wait_exit(), 0);
  EXPECT_FALSE(fs::exists(sock_b));
}

TEST_F(Cellbenchd, CliStatusAndRuns) {
  Daemon d({"--state-dir", dir_.string(), "--socket", socket()});
  ASSERT_TRUE(d.connect(socket()));
  auto r = run_process({kCli, "status", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("state dir: " + dir_.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run:       none"), std::string::npos) << r.out;

  r = run_process({kCli, "status", "--socket", socket(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["protocol_version"], 1);

  r = run_process({kCli, "status", "--socket", socket(), "--watch", "--interval", "0.05",
                   "--updates", "3", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int lines = 0;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    EXPECT_TRUE(json::parse(line).contains("uptime_s"));
    ++lines;
  }
  EXPECT_EQ(lines, 3);

  r = run_process({kCli, "runs", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "no runs\n");
  r = run_process({kCli, "runs", "--socket", socket(), "--json"});
  EXPECT_EQ(r.out, "[]\n");

  // ... or from $CELLBENCH_SOCKET ...
  ::setenv("CELLBENCH_SOCKET", socket().c_str(), 1);
  r = run_process({kCli, "runs"});
  ::unsetenv("CELLBENCH_SOCKET");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "no runs\n");

  // ... or from --config.
  json doc = json::parse(read_text(kSim));
  doc["daemon"]["state_dir"] = dir_.string();
  doc["daemon"]["socket"] = socket();
  r = run_process({kCli, "status", "--config", write("c.json", doc.dump())});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(Cellbenchd, CliSaysClearlyWhenTheDaemonIsNotRunning) {
  const auto r = run_process({kCli, "status", "--socket", (dir_ / "nobody.sock").string()});
  EXPECT_EQ(r.exit_code, 69);
  EXPECT_NE(r.err.find("cannot connect to cellbenchd at " + (dir_ / "nobody.sock").string()),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("is cellbenchd running?"), std::string::npos) << r.err;
  const auto runs = run_process({kCli, "runs", "--socket", (dir_ / "nobody.sock").string()});
  EXPECT_EQ(runs.exit_code, 69);
}

}  // namespace
