// Link loss during a run on the simulated cell: a tracker stall and a dropped EKI connection
// (sim.fault) each pause the run with a reason naming the device; when the link is back the run
// resumes by itself (run.auto_resume, default on) and completes with every measurement.
// Driven only through the socket.
#include <gtest/gtest.h>

#include <cctype>
#include <string>
#include <vector>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

class LinkLoss : public ::testing::Test {
 protected:
  void TearDown() override { print_log_on_failure(h_.daemon); }
  // Without the PLC: a PLC poll timing out on a loaded machine opens the interlocks, a pause only
  // an operator resumes (the Interlocks test covers those).
  static json config() {
    json patch = cell_patch(10.0, false);
    patch["plc"] = nullptr;
    patch["sim"]["plc"] = json{{"enabled", false}};
    return sim_config(patch);
  }
  Harness h_{config(), "linkloss"};
};

TEST_F(LinkLoss, TrackerStallAndEkiDropPauseAndTheRunCompletes) {
  constexpr int kCycles = 2;
  auto rpc = h_.daemon.start_and_connect();
  rpc->subscribe({"state"});
  const json truth = rpc->call("sim.truth");
  CB_SKIP_IF_MISSING(truth, "sim.truth", "the device layer (H1)");
  ASSERT_TRUE(truth.contains("result")) << truth.dump();
  const json set = set_true_calibration(*rpc, truth["result"]);
  CB_SKIP_IF_MISSING(set, "calibration.set", "the run orchestrator (H2)");
  ASSERT_TRUE(set.contains("result")) << set.dump();
  const json started = rpc->call("test.start", {{"test", "pose"}, {"cycles", kCycles}});
  ASSERT_TRUE(started.contains("result")) << started.dump();
  const std::int64_t id = started["result"]["run_id"];

  const auto to = [](const std::string& state) {
    return [state](const json& p) { return p.value("to", "") == state; };
  };

  // 1. Tracker stall while the run measures. 10 s: well beyond the orchestrator's grace period
  // for a link that is down (0.3 s of host time), whether read as host or program seconds.
  ASSERT_TRUE(wait_state(*rpc, id, to("measuring"), 120s)) << "the run never measured";
  const json stall =
      rpc->call("sim.fault", {{"device", "tracker"}, {"kind", "stall"}, {"duration_s", 10.0}});
  CB_SKIP_IF_MISSING(stall, "sim.fault", "the device layer (H1)");
  ASSERT_TRUE(stall.contains("result")) << stall.dump();
  auto paused = wait_state(*rpc, id, to("paused"), 120s);
  ASSERT_TRUE(paused) << "a tracker stall did not pause the run";
  EXPECT_NE(lower(paused->message["params"].value("reason", "")).find("tracker"), std::string::npos)
      << paused->message.dump();
  auto resumed = wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "paused"; }, 120s);
  ASSERT_TRUE(resumed) << "the run did not resume after the tracker came back";
  EXPECT_EQ(resumed->message["params"].value("event", ""), "resume") << resumed->message.dump();

  // 2. The EKI connection dropped while the robot moves.
  ASSERT_TRUE(wait_state(*rpc, id, to("moving"), 120s)) << "the run did not move again";
  const json drop = rpc->call("sim.fault", {{"device", "eki"}, {"kind", "drop"}});
  ASSERT_TRUE(drop.contains("result")) << drop.dump();
  paused = wait_state(*rpc, id, to("paused"), 120s);
  ASSERT_TRUE(paused) << "an EKI drop did not pause the run";
  const std::string reason = lower(paused->message["params"].value("reason", ""));
  EXPECT_TRUE(reason.find("eki") != std::string::npos || reason.find("robot") != std::string::npos)
      << paused->message.dump();
  resumed = wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "paused"; }, 120s);
  ASSERT_TRUE(resumed) << "the run did not resume after EKI reconnected";
  EXPECT_EQ(resumed->message["params"].value("event", ""), "resume") << resumed->message.dump();

  // 3. It completes, with every pose of every cycle measured once.
  const json end = wait_run_end_unpaused(*rpc, id, 200s);
  ASSERT_FALSE(end.is_null()) << "the run did not end within 200 s after the faults";
  const json run = rpc->result("runs.get", {{"id", id}});
  ASSERT_EQ(end["to"], "done") << end.dump() << "\n" << run.dump(2);
  int pauses = 0;
  int resumes = 0;
  for (const auto& t : run["transitions"]) {
    pauses += t["event"] == "pause" ? 1 : 0;
    resumes += t["event"] == "resume" ? 1 : 0;
  }
  EXPECT_EQ(pauses, 2) << run["transitions"].dump(2);
  EXPECT_EQ(resumes, 2) << run["transitions"].dump(2);
  EXPECT_EQ(run["samples"]["attained_poses"], 5 * kCycles) << run["samples"].dump();
  const json poses = run["results"]["characteristics"]["poses"];
  ASSERT_EQ(poses.size(), 5U) << run["results"].dump(2);
  for (const auto& p : poses) EXPECT_EQ(p["n"], kCycles) << p.dump();
  // Nothing else went wrong: the daemon is healthy and idle.
  const json status = rpc->result("status");
  EXPECT_EQ(status["run"]["state"], "done");
}

}  // namespace
}  // namespace cellbench::integration
