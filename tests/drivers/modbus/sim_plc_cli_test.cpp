// `cellbench-sim plc` as a process: serves Modbus TCP, flips inputs from stdin commands, quits.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "cellbench/modbus/modbus_client.hpp"

extern char** environ;  // NOLINT: POSIX

namespace {

using cellbench::modbus::BitTable;

/// The simulator with pipes on stdin and stdout.
class SimProcess {
 public:
  explicit SimProcess(std::vector<std::string> args) {
    int in[2];
    int out[2];
    EXPECT_EQ(::pipe2(in, O_CLOEXEC), 0);
    EXPECT_EQ(::pipe2(out, O_CLOEXEC), 0);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    args.insert(args.begin(), CELLBENCH_SIM);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    ::close(in[0]);
    ::close(out[1]);
    stdin_ = in[1];
    stdout_ = out[0];
  }
  SimProcess(const SimProcess&) = delete;
  SimProcess& operator=(const SimProcess&) = delete;
  ~SimProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (stdin_ >= 0) ::close(stdin_);
    ::close(stdout_);
  }

  /// The next stdout line ("" after 30 s or at EOF).
  std::string line() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      if (const auto nl = buf_.find('\n'); nl != std::string::npos) {
        std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return l;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return "";
      pollfd p{stdout_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
      char b[256];
      const auto n = ::read(stdout_, b, sizeof b);
      if (n <= 0) return "";
      buf_.append(b, static_cast<std::size_t>(n));
    }
  }
  void send(const std::string& text) const {
    ASSERT_EQ(::write(stdin_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
  int stdin_ = -1;
  int stdout_ = -1;
  std::string buf_;
};

TEST(SimPlcCli, ServesAndFlipsInputsFromStdin) {
  SimProcess sim({"plc", "--port", "0", "--closed", "0,2"});
  const std::string first = sim.line();
  const std::string prefix = "plc sim listening on tcp 127.0.0.1:";
  ASSERT_EQ(first.rfind(prefix, 0), 0U) << first;
  cellbench::modbus::ModbusLinkConfig link;
  link.port = std::stoi(first.substr(prefix.size()));
  link.response_timeout_ms = 2000;
  cellbench::modbus::ModbusClient client(link);
  client.connect();
  EXPECT_TRUE(client.read_bit(BitTable::kDiscreteInput, 0));
  EXPECT_FALSE(client.read_bit(BitTable::kDiscreteInput, 1));
  EXPECT_TRUE(client.read_bit(BitTable::kDiscreteInput, 2));
  sim.send("di 0 0\n");
  EXPECT_EQ(sim.line(), "di 0 0");
  EXPECT_FALSE(client.read_bit(BitTable::kDiscreteInput, 0));
  client.write_coil(5, true);
  sim.send("coil 5\n");
  EXPECT_EQ(sim.line(), "coil 5 1");
  sim.send("nonsense\nquit\n");
  EXPECT_EQ(sim.line().rfind("plc sim: 1 clients", 0), 0U);
  EXPECT_EQ(sim.wait(), 0);
}

}  // namespace
