// kill -9 of cellbenchd in the middle of a run, then a restart on the same state directory: every
// sample the daemon had reported as committed is still there, the run is marked interrupted, and
// the daemon takes new runs. Driven only through the control socket.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <thread>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

std::int64_t count(const json& run, const char* what) {
  return run["samples"].value(what, std::int64_t{0});
}

class CrashRecovery : public ::testing::Test {
 protected:
  void TearDown() override { print_log_on_failure(h_.daemon); }
  // Real time: the calibration run lasts long enough to be killed in the middle of it.
  Harness h_{sim_config(cell_patch(1.0, true)), "crash"};
};

TEST_F(CrashRecovery, KillNineMidRunKeepsEveryCommittedSample) {
  auto rpc = h_.daemon.start_and_connect();
  rpc->subscribe({"state", "samples"});
  const json started = rpc->call("calibrate", {{"kind", "joint"}});
  CB_SKIP_IF_MISSING(started, "calibrate", "the run orchestrator (H2)");
  ASSERT_TRUE(started.contains("result")) << started.dump();
  const std::int64_t id = started["result"]["run_id"];

  // Let the run record for a while: several committed batches of robot and tracker samples.
  json run;
  json before;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  for (;;) {
    run = rpc->result("runs.get", {{"id", id}});
    before = rpc->result("status");
    ASSERT_FALSE(is_terminal(run["state"]))
        << "the run ended before it could be killed: " << run.dump();
    if (count(run, "robot") > 0 && count(run, "tracker") > 0 &&
        before["storage"].value("committed_batches", 0) >= 5) {
      break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline)
        << "no samples committed for run " << id << ": " << run.dump() << "\n"
        << before.dump();
    std::this_thread::sleep_for(50ms);  // polling a condition, bounded by the deadline
  }
  // What the daemon has reported durable, read again just before the kill. runs.get counts rows
  // in the database; status.storage.committed_samples counts samples of committed batches (only
  // this run records samples in this fresh state directory).
  run = rpc->result("runs.get", {{"id", id}});
  before = rpc->result("status");
  const std::int64_t committed = before["storage"]["committed_samples"];
  ASSERT_GT(committed, 0);
  h_.daemon.kill9();
  EXPECT_TRUE(rpc->wait_closed(30s));
  rpc.reset();

  auto again = h_.daemon.start_and_connect();
  const json after = again->result("runs.get", {{"id", id}});
  EXPECT_EQ(after["state"], "interrupted") << after.dump();
  ASSERT_FALSE(after["transitions"].empty());
  EXPECT_EQ(after["transitions"].back()["event"], "restart") << after["transitions"].dump();
  EXPECT_FALSE(after["ended_at_us"].is_null());
  EXPECT_GE(count(after, "robot"), count(run, "robot")) << after["samples"].dump();
  EXPECT_GE(count(after, "tracker"), count(run, "tracker")) << after["samples"].dump();
  EXPECT_GE(count(after, "attained_poses"), count(run, "attained_poses"));
  EXPECT_GE(count(after, "robot") + count(after, "tracker") + count(after, "attained_poses"),
            committed)
      << "samples reported committed before the kill are missing: " << after["samples"].dump();

  const json status = again->result("status");
  const auto interrupted = status["interrupted_runs"].get<std::vector<std::int64_t>>();
  EXPECT_NE(std::find(interrupted.begin(), interrupted.end(), id), interrupted.end())
      << status.dump();
  EXPECT_TRUE(status["run"].is_null()) << "nothing is active after the restart";
  EXPECT_EQ(again->result("runs.list")["runs"][0]["state"], "interrupted");

  // The restarted daemon is not stuck on the dead run: a new one starts and can be aborted.
  again->subscribe({"state"});
  const json next = again->call("calibrate", {{"kind", "joint"}});
  ASSERT_TRUE(next.contains("result")) << next.dump();
  const std::int64_t id2 = next["result"]["run_id"];
  EXPECT_GT(id2, id);
  const json aborted = again->result("run.abort", {{"id", id2}, {"reason", "test over"}});
  EXPECT_EQ(aborted["state"], "aborted");
  const json end = wait_run_end(*again, id2, 60s);
  EXPECT_EQ(end.value("to", ""), "aborted") << end.dump();
  // The interrupted run is untouched by the new one.
  EXPECT_EQ(again->result("runs.get", {{"id", id}})["samples"], after["samples"]);
  EXPECT_EQ(h_.daemon.terminate(), std::optional<int>(0));
}

TEST_F(CrashRecovery, SigtermMidRunStopsCleanly) {
  auto rpc = h_.daemon.start_and_connect();
  rpc->subscribe({"state"});
  const json started = rpc->call("calibrate", {{"kind", "joint"}});
  CB_SKIP_IF_MISSING(started, "calibrate", "the run orchestrator (H2)");
  ASSERT_TRUE(started.contains("result")) << started.dump();
  const std::int64_t id = started["result"]["run_id"];
  // Wait until the run is under way (past connecting), then stop the daemon.
  ASSERT_TRUE(wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "connecting"; }, 120s))
      << "the run never left connecting";
  const json run = rpc->result("runs.get", {{"id", id}});
  ASSERT_FALSE(is_terminal(run["state"])) << run.dump();
  EXPECT_EQ(h_.daemon.terminate(), std::optional<int>(0)) << "no clean exit on SIGTERM";

  auto again = h_.daemon.start_and_connect();
  const json after = again->result("runs.get", {{"id", id}});
  EXPECT_EQ(after["state"], "interrupted") << after.dump();
  EXPECT_EQ(after["transitions"].back()["event"], "shutdown") << after["transitions"].dump();
  EXPECT_GE(count(after, "robot"), count(run, "robot"));
  EXPECT_GE(count(after, "tracker"), count(run, "tracker"));
}

}  // namespace
}  // namespace cellbench::integration
