// `cellbench tracker probe` run as a program against the simulated tracker (in this process).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cellbench/test/run_process.hpp"
#include "tracker_sim_fixture.hpp"

namespace {

using namespace cellbench::test;  // NOLINT(google-build-using-namespace)

class TrackerProbeCli : public ::testing::Test {
 protected:
  void start(sim::TrackerSimServer::Link link, sim::SimTrackerConfig cfg = default_sim_config()) {
    server_ = std::make_unique<sim::TrackerSimServer>(std::move(cfg), hold_truth(), link);
    server_->start();
  }
  [[nodiscard]] std::string tcp_address() const {
    return "127.0.0.1:" + std::to_string(server_->tcp_port());
  }
  void TearDown() override {
    if (server_) server_->stop();
  }
  std::unique_ptr<sim::TrackerSimServer> server_;
};

void expect_frames_right(const nlohmann::json& j, std::size_t n) {
  ASSERT_EQ(j.at("stats").at("frames").get<std::size_t>(), n);
  const auto& frames = j.at("frames");
  ASSERT_EQ(frames.size(), 2 * n);  // two tools per frame
  for (const auto& f : frames) {
    const std::string handle = f.at("handle");
    ASSERT_TRUE(handle == "0A" || handle == "0B") << handle;
    EXPECT_EQ(f.at("status"), "ok");
    ASSERT_EQ(f.at("q").size(), 4U);
    ASSERT_EQ(f.at("p_mm").size(), 3U);
    const auto& expect = handle == "0A" ? kTargetInTracker : kReferenceInTracker;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(f.at("p_mm")[k].get<double>(), expect[k], 0.1) << f.dump();
    }
    EXPECT_NEAR(f.at("rms_mm").get<double>(), 0.08, 1e-6);  // float32 in BX
    EXPECT_TRUE(f.at("frame").is_number_unsigned());
  }
  EXPECT_GT(j.at("stats").at("rate_hz").get<double>(), 0.0);
}

TEST_F(TrackerProbeCli, JsonOverTcp) {
  start(sim::TrackerSimServer::Link::kTcp);
  const auto r = run_process(
      {CELLBENCH_CLI, "tracker", "probe", "--tcp", tcp_address(), "--frames", "20", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  expect_frames_right(j, 20);
  EXPECT_EQ(j.at("stats").at("crc_errors"), 0);
  EXPECT_EQ(j.at("stats").at("timeouts"), 0);
  EXPECT_EQ(j.at("stats").at("missing"), 0);
}

TEST_F(TrackerProbeCli, JsonOverPtyWithBx) {
  start(sim::TrackerSimServer::Link::kPty);
  const auto r = run_process({CELLBENCH_CLI, "tracker", "probe", "--serial", server_->pty_path(),
                              "--baud", "115200", "--frames", "15", "--bx", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_frames_right(nlohmann::json::parse(r.out), 15);
  EXPECT_GE(server_->counters().breaks, 1U);
}

TEST_F(TrackerProbeCli, BadCrcRepliesAreCountedNeverPrinted) {
  start(sim::TrackerSimServer::Link::kTcp);
  server_->inject({sim::SimFault::Kind::kFlipCrc, 4});  // the first four TX replies
  const auto r = run_process(
      {CELLBENCH_CLI, "tracker", "probe", "--tcp", tcp_address(), "--frames", "10", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("stats").at("crc_errors"), 4);
  expect_frames_right(j, 10);
}

TEST_F(TrackerProbeCli, MissingToolIsReportedAsMissing) {
  auto cfg = default_sim_config();
  cfg.volume.max_mm[2] = -1300.0;  // robot target out of volume -> MISSING
  start(sim::TrackerSimServer::Link::kTcp, cfg);
  const auto r = run_process(
      {CELLBENCH_CLI, "tracker", "probe", "--tcp", tcp_address(), "--frames", "5", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("stats").at("missing"), 5);
  for (const auto& f : j.at("frames")) {
    if (f.at("handle") == "0A") {
      EXPECT_EQ(f.at("status"), "missing");
      EXPECT_TRUE(f.at("p_mm").is_null());
    }
  }
}

TEST_F(TrackerProbeCli, TextReport) {
  auto cfg = default_sim_config();
  cfg.noise_mm = 0.0;  // exact numbers in the text
  start(sim::TrackerSimServer::Link::kTcp, cfg);
  const auto r =
      run_process({CELLBENCH_CLI, "tracker", "probe", "--tcp", tcp_address(), "--frames", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("0A  frame "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("p_mm [500.00 0.00 -1250.00]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames 3, missing 0, crc errors 0, timeouts 0, rate "), std::string::npos)
      << r.out;
}

TEST(TrackerProbeCliUsage, NeedsExactlyOneLink) {
  auto r = run_process({CELLBENCH_CLI, "tracker", "probe", "--frames", "3"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_process(
      {CELLBENCH_CLI, "tracker", "probe", "--tcp", "127.0.0.1:1", "--serial", "/dev/null"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_process({CELLBENCH_CLI, "tracker", "probe", "--tcp", "127.0.0.1:notaport"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(TrackerProbeCliUsage, UnreachableTrackerIsExit69) {
  // Bind and close a socket to get a port nobody listens on.
  int port = 0;
  {
    auto s = std::make_unique<sim::TrackerSimServer>(default_sim_config(), hold_truth(),
                                                     sim::TrackerSimServer::Link::kTcp);
    s->start();
    port = s->tcp_port();
    s->stop();
  }
  const auto r = run_process(
      {CELLBENCH_CLI, "tracker", "probe", "--tcp", "127.0.0.1:" + std::to_string(port), "--json"});
  EXPECT_EQ(r.exit_code, 69);
  EXPECT_NE(r.err.find("connect"), std::string::npos) << r.err;
}

}  // namespace
