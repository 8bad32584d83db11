// `cellbench-sim tracker` as a program: the driver talks to it over TCP and over its pty.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cellbench/test/run_process.hpp"
#include "cellbench/tracker/ndi_session.hpp"
#include "cellbench/tracker/serial_transport.hpp"
#include "cellbench/tracker/tcp_transport.hpp"

namespace {

namespace trk = cellbench::tracker;

/// Runs the simulator in the background for a few seconds and reads its first output line.
class SimProcess {
 public:
  explicit SimProcess(const std::string& args) {
    pipe_ = ::popen((std::string(CELLBENCH_SIM) + " tracker " + args).c_str(), "r");
    if (pipe_ == nullptr) return;
    char buf[256] = {};
    if (std::fgets(buf, sizeof buf, pipe_) != nullptr) first_line_ = buf;
  }
  SimProcess(const SimProcess&) = delete;
  SimProcess& operator=(const SimProcess&) = delete;
  ~SimProcess() {
    if (pipe_ != nullptr) ::pclose(pipe_);  // waits for --duration-s to end
  }
  [[nodiscard]] const std::string& first_line() const { return first_line_; }

 private:
  FILE* pipe_ = nullptr;
  std::string first_line_;
};

std::size_t track(trk::Transport& t, int polls) {
  t.open(std::chrono::milliseconds(2000));
  trk::LinkStats stats;
  trk::NdiSession s(t, trk::NdiSessionConfig{}, stats);
  s.start();
  trk::TrackingReply reply;
  std::size_t ok = 0;
  for (int i = 0; i < polls; ++i) {
    std::int64_t a = 0;
    std::int64_t b = 0;
    if (s.poll(reply, a, b) == trk::PollOutcome::kReply && reply.tools.size() == 2 &&
        reply.tools[0].status == trk::ToolStatus::kValid) {
      ++ok;
    }
  }
  s.stop();
  return ok;
}

TEST(TrackerSimCli, ServesTcpOnAnEphemeralPort) {
  const SimProcess sim("--tcp-port 0 --reference --rate-hz 120 --duration-s 3");
  const std::string prefix = "tracker sim listening on tcp 127.0.0.1:";
  ASSERT_EQ(sim.first_line().rfind(prefix, 0), 0U) << sim.first_line();
  const auto port = static_cast<std::uint16_t>(std::stoul(sim.first_line().substr(prefix.size())));
  trk::TcpTransport t("127.0.0.1", port);
  EXPECT_EQ(track(t, 20), 20U);
}

TEST(TrackerSimCli, ServesAPty) {
  const SimProcess sim("--pty --reference --duration-s 3");
  const std::string prefix = "tracker sim on pty ";
  ASSERT_EQ(sim.first_line().rfind(prefix, 0), 0U) << sim.first_line();
  std::string path = sim.first_line().substr(prefix.size());
  path.pop_back();  // newline
  trk::SerialTransport t(path, 9600);
  EXPECT_EQ(track(t, 20), 20U);
}

TEST(TrackerSimCli, BadFaultSpecIsUsageError) {
  const auto r = cellbench::test::run_process({CELLBENCH_SIM, "tracker", "--fault", "melt@1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown fault kind 'melt'"), std::string::npos) << r.err;
}

}  // namespace
