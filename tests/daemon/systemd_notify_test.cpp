// cellbenchd's sd_notify messages read from a notify socket the test owns (as systemd would):
// READY with STATUS once the control socket is up, WATCHDOG at half WATCHDOG_USEC, no WATCHDOG
// while the io loop is stalled (debug.stall, enabled by daemon.debug.allow_stall), STATUS on an
// interlock opening, STOPPING on SIGTERM.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/control_client.hpp"
#include "cellbench/test/temp_dir.hpp"

extern char** environ;  // NOLINT: POSIX

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::ControlClient;
using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr auto kWait = 30s;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The notify socket: a datagram socket the test binds; a thread records every message.
class NotifySocket {
 public:
  struct Message {
    Clock::time_point at;
    std::string text;
  };

  explicit NotifySocket(std::string path) : path_(std::move(path)) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << path_;
    thread_ = std::thread([this] { run(); });
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  ~NotifySocket() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// Waits for a message (after the first `from`) for which `pred` holds; returns its index.
  std::optional<std::size_t> wait(const std::function<bool(const Message&)>& pred,
                                  std::size_t from = 0) {
    std::unique_lock lock(mutex_);
    std::optional<std::size_t> found;
    cv_.wait_for(lock, kWait, [&] {
      for (std::size_t i = from; i < messages_.size(); ++i) {
        if (pred(messages_[i])) {
          found = i;
          return true;
        }
      }
      return false;
    });
    return found;
  }
  std::vector<Message> messages() {
    std::lock_guard lock(mutex_);
    return messages_;
  }

 private:
  void run() {
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;  // 50 ms: notices stop_
      char buf[4096];
      const auto n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::lock_guard lock(mutex_);
      messages_.push_back({Clock::now(), std::string(buf, static_cast<std::size_t>(n))});
      cv_.notify_all();
    }
  }

  std::string path_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Message> messages_;
  std::thread thread_;
};

bool has_line(const NotifySocket::Message& m, const std::string& line) {
  std::istringstream in(m.text);
  for (std::string l; std::getline(in, l);) {
    if (l == line) return true;
  }
  return false;
}

/// cellbenchd with extra environment entries; killed by the destructor if still running.
class Daemon {
 public:
  Daemon(const std::vector<std::string>& args, const std::vector<std::string>& extra_env) {
    std::vector<std::string> argv{CELLBENCHD};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargs;
    for (auto& a : argv) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string s = *e;
      if (s.rfind("NOTIFY_SOCKET=", 0) != 0 && s.rfind("WATCHDOG_", 0) != 0) env_.push_back(s);
    }
    env_.insert(env_.end(), extra_env.begin(), extra_env.end());
    std::vector<char*> cenv;
    for (auto& e : env_) cenv.push_back(e.data());
    cenv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    EXPECT_EQ(posix_spawn(&pid_, cargs[0], &fa, nullptr, cargs.data(), cenv.data()), 0);
    posix_spawn_file_actions_destroy(&fa);
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;
  ~Daemon() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  void signal(int sig) const { ::kill(pid_, sig); }
  int wait_exit() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
  std::vector<std::string> env_;
};

class SystemdNotify : public ::testing::Test {
 protected:
  SystemdNotify() : dir_("cb_sdn") {
    doc_ = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json"));
    doc_["daemon"]["state_dir"] = dir_.path().string();
  }
  std::string socket() const { return (dir_.path() / "cellbench.sock").string(); }
  std::string config() const { return dir_.write("cellbenchd.json", doc_.dump()); }

  cellbench::test::TempDir dir_;
  json doc_;
};

TEST_F(SystemdNotify, ReadyWatchdogStallStatusStopping) {
  doc_["daemon"]["debug"] = {{"allow_stall", true}};
  NotifySocket notify((dir_.path() / "notify.sock").string());
  Daemon d({"--config", config(), "--log", "console"},
           {"NOTIFY_SOCKET=" + notify.path(), "WATCHDOG_USEC=400000"});

  const auto ready = notify.wait([](const auto& m) { return has_line(m, "READY=1"); });
  ASSERT_TRUE(ready) << "no READY=1";
  const auto msgs = notify.messages();
  EXPECT_NE(msgs[*ready].text.find("STATUS=running; control socket " + socket()), std::string::npos)
      << msgs[*ready].text;
  // Pings every WATCHDOG_USEC / 2 = 200 ms; wait for three.
  std::size_t from = *ready;
  for (int i = 0; i < 3; ++i) {
    const auto w = notify.wait([](const auto& m) { return has_line(m, "WATCHDOG=1"); }, from);
    ASSERT_TRUE(w) << "watchdog ping " << i;
    from = *w + 1;
  }

  // Stall the io loop for 2 s: no ping can be sent meanwhile.
  auto client = ControlClient::connect_unix(socket());
  const auto before = Clock::now();
  const json r = json::parse(client.call("debug.stall", R"({"seconds": 2.0})", kWait));
  const auto after = Clock::now();
  ASSERT_TRUE(r.contains("result")) << r.dump();
  ASSERT_GE(after - before, 2s);
  const auto resumed =
      notify.wait([&](const auto& m) { return has_line(m, "WATCHDOG=1") && m.at > after; });
  ASSERT_TRUE(resumed) << "pings resume after the stall";
  Clock::duration longest{0};
  std::optional<Clock::time_point> last;
  for (const auto& m : notify.messages()) {
    if (!has_line(m, "WATCHDOG=1")) continue;
    if (last) longest = std::max(longest, m.at - *last);
    last = m.at;
  }
  // The stall is 2 s and pings come every 0.2 s, so a gap of at least 1.8 s must be there.
  EXPECT_GE(longest, 1800ms) << "the watchdog was fed while the io loop was stuck";

  // An interlock opening shows in STATUS.
  const json set =
      json::parse(client.call("sim.plc.set", R"({"input":"door_closed","closed":false})"));
  ASSERT_TRUE(set.contains("result")) << set.dump();
  EXPECT_TRUE(notify.wait([](const auto& m) {
    return has_line(m, "STATUS=running; interlock open: door_closed open");
  }));

  d.signal(SIGTERM);
  EXPECT_TRUE(notify.wait([](const auto& m) { return has_line(m, "STOPPING=1"); }));
  EXPECT_EQ(d.wait_exit(), 0);
}

TEST_F(SystemdNotify, StuckRsiReplyThreadStopsTheWatchdog) {
  doc_["daemon"]["debug"] = {{"allow_stall", true}};
  NotifySocket notify((dir_.path() / "notify.sock").string());
  Daemon d({"--config", config(), "--log", "console"},
           {"NOTIFY_SOCKET=" + notify.path(), "WATCHDOG_USEC=400000"});
  const auto ready = notify.wait([](const auto& m) { return has_line(m, "READY=1"); });
  ASSERT_TRUE(ready) << "no READY=1";
  auto client = ControlClient::connect_unix(socket());
  // The simulated KRC streams RSI to the daemon; the reply thread runs once RSI is up.
  const auto deadline = Clock::now() + kWait;
  json r;
  do {
    r = json::parse(client.call("debug.stall", R"({"seconds": 3.0, "loop": "rsi"})"));
    if (r.contains("result")) break;
    std::this_thread::sleep_for(100ms);
  } while (Clock::now() < deadline);
  ASSERT_TRUE(r.contains("result")) << r.dump();
  const auto stalled_at = Clock::now();
  const auto unhealthy = notify.wait([&](const auto& m) {
    return m.at > stalled_at &&
           m.text.find("STATUS=unhealthy: rsi: reply thread stuck") != std::string::npos;
  });
  ASSERT_TRUE(unhealthy) << "the stuck RSI thread was not reported";
  const auto healthy =
      notify.wait([&](const auto& m) { return m.at > stalled_at && has_line(m, "STATUS=running"); },
                  *unhealthy);
  ASSERT_TRUE(healthy) << "healthy again after the stall";
  const auto msgs = notify.messages();
  for (std::size_t i = *unhealthy; i < *healthy; ++i) {
    EXPECT_FALSE(has_line(msgs[i], "WATCHDOG=1")) << "fed while the RSI thread was stuck";
  }
  EXPECT_TRUE(notify.wait([](const auto& m) { return has_line(m, "WATCHDOG=1"); }, *healthy))
      << "pings resume";
  const json bad = json::parse(client.call("debug.stall", R"({"seconds": 1.0, "loop": "eki"})"));
  EXPECT_EQ(bad.at("error").at("code"), -32602) << bad.dump();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_exit(), 0);
}

TEST_F(SystemdNotify, StallIsOffByDefaultAndNoWatchdogWithoutSystemd) {
  NotifySocket notify((dir_.path() / "notify.sock").string());
  Daemon d({"--config", config(), "--log", "console"}, {"NOTIFY_SOCKET=" + notify.path()});
  ASSERT_TRUE(notify.wait([](const auto& m) { return has_line(m, "READY=1"); }));
  auto client = ControlClient::connect_unix(socket());
  const json r = json::parse(client.call("debug.stall", R"({"seconds": 1.0})"));
  EXPECT_EQ(r.at("error").at("code"), -32601) << r.dump();
  d.signal(SIGTERM);
  EXPECT_TRUE(notify.wait([](const auto& m) { return has_line(m, "STOPPING=1"); }));
  EXPECT_EQ(d.wait_exit(), 0);
  for (const auto& m : notify.messages()) {
    EXPECT_FALSE(has_line(m, "WATCHDOG=1")) << "no WATCHDOG_USEC: no pings";
  }
}

}  // namespace
