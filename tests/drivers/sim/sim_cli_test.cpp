// The cellbench-sim program's krc subcommand, run as a real process against RsiLink.
#include <gtest/gtest.h>

#include <string>

#include "cellbench/kuka/rsi_link.hpp"
#include "cellbench/test/run_process.hpp"

namespace {

using cellbench::test::run_process;

TEST(SimKrcCli, StreamsRsiToTheGivenTarget) {
  cellbench::kuka::RsiLinkConfig cfg;
  cfg.bind_host = "127.0.0.1";
  cfg.bind_port = 0;
  cellbench::kuka::RsiLink link(cfg);
  link.start();
  const auto r = run_process({CELLBENCH_SIM, "krc", "--no-eki", "--rsi-target",
                              "127.0.0.1:" + std::to_string(link.local_port()), "--time-scale", "4",
                              "--duration", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("RSI -> 127.0.0.1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sent "), std::string::npos) << r.err;  // the summary line
  cellbench::kuka::RsiState st;
  ASSERT_TRUE(link.try_pop(st));
  EXPECT_TRUE(st.has(cellbench::kuka::RsiState::kRIst));
  EXPECT_TRUE(st.has(cellbench::kuka::RsiState::kASPos));
  EXPECT_GT(link.stats().cycles, 0u);
  EXPECT_EQ(link.stats().malformed, 0u);
}

TEST(SimKrcCli, UsageErrorsAreExitCode2) {
  EXPECT_EQ(run_process({CELLBENCH_SIM, "krc", "--cycle-ms", "5"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_SIM, "krc", "--rsi-target", "nohost"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_SIM}).exit_code, 2);
}

TEST(SimCellCli, RunsKrcAndTrackerInOneProcess) {
  cellbench::kuka::RsiLinkConfig cfg;
  cfg.bind_host = "127.0.0.1";
  cfg.bind_port = 0;
  cellbench::kuka::RsiLink link(cfg);
  link.start();
  const auto r = run_process({CELLBENCH_SIM, "cell", "--eki-port", "0", "--rsi-target",
                              "127.0.0.1:" + std::to_string(link.local_port()), "--tcp-port", "0",
                              "--time-scale", "2", "--base", "0,0,-2000", "--target", "0,0,50",
                              "--duration", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("tracker sim listening on tcp 127.0.0.1:"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("the tracker observes the KRC's true TCP"), std::string::npos) << r.err;
  cellbench::kuka::RsiState st;
  EXPECT_TRUE(link.try_pop(st)) << "the KRC half streams RSI";
}

TEST(SimCellCli, UsageErrorsAreExitCode2) {
  EXPECT_EQ(run_process({CELLBENCH_SIM, "cell", "--base", "1,2"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_SIM, "cell", "--rsi-target", "nohost"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_SIM, "cell", "--circle", "0,0,0,1,1"}).exit_code, 2);
}

}  // namespace
