// An interlock opening mid-move on the simulated cell (cellbenchd with its simulated PLC, KRC and
// tracker): the robot stops, the run pauses naming the input, nothing moves while it is open,
// closing it does not resume the run but an operator's run.resume does, and the PLC's outputs
// follow the run state. Driven only through the socket.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <thread>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

class Interlocks : public ::testing::Test {
 protected:
  void TearDown() override { print_log_on_failure(h_.daemon); }
  Harness h_{sim_config(cell_patch(5.0, false)), "interlock"};
};

TEST_F(Interlocks, DoorOpeningMidMoveStopsPausesAndWaitsForTheOperator) {
  auto rpc = h_.daemon.start_and_connect();
  rpc->subscribe({"state"});
  const json truth = rpc->result("sim.truth");
  ASSERT_TRUE(set_true_calibration(*rpc, truth).contains("result"));
  const auto outputs = [&] { return rpc->result("sim.plc.get")["outputs"]; };
  ASSERT_TRUE(
      eventually([&] { return rpc->result("status")["plc"].value("all_closed", false); }, 30s))
      << rpc->result("status")["plc"].dump();
  EXPECT_FALSE(outputs().value("test_running", true)) << "no run yet";

  const json started = rpc->call("test.start", {{"test", "pose"}, {"cycles", 2}});
  ASSERT_TRUE(started.contains("result")) << started.dump();
  const std::int64_t id = started["result"]["run_id"];
  const auto to = [](const std::string& state) {
    return [state](const json& p) { return p.value("to", "") == state; };
  };
  // Open the door while the robot travels to a pose.
  ASSERT_TRUE(wait_state(*rpc, id, to("moving"), 120s)) << "the run never moved";
  EXPECT_TRUE(eventually([&] { return outputs().value("test_running", false); }, 10s))
      << "test_running follows the run";
  ASSERT_TRUE(
      rpc->call("sim.plc.set", {{"input", "door_closed"}, {"closed", false}}).contains("result"));
  const auto paused = wait_state(*rpc, id, to("paused"), 60s);
  ASSERT_TRUE(paused) << "an open door did not pause the run";
  EXPECT_NE(paused->message["params"].value("reason", "").find("door_closed"), std::string::npos)
      << paused->message.dump();
  EXPECT_TRUE(eventually(
      [&] {
        const json o = outputs();
        return !o.value("test_running", true) && o.value("alarm", false);
      },
      10s))
      << "paused by an interlock: test_running off, alarm on: " << outputs().dump();

  // Nothing moves while it is open: the true flange pose stays where the stop left it (the servo
  // settles within a few 100 ms of program time; compare two instants 1 s apart after that).
  std::this_thread::sleep_for(1s);
  const std::int64_t t_a = now_us();
  std::this_thread::sleep_for(1s);
  const std::int64_t t_b = now_us();
  // A resume while the door is open is refused by the motion permit: the run pauses again.
  const auto pauses = [&] {
    int n = 0;
    const json run = rpc->result("runs.get", {{"id", id}});
    for (const auto& t : run["transitions"]) {
      n += t["event"] == "pause" ? 1 : 0;
    }
    return n;
  };
  ASSERT_EQ(pauses(), 1);
  ASSERT_TRUE(rpc->call("run.resume", {{"id", id}}).contains("result"));
  EXPECT_TRUE(eventually([&] { return pauses() == 2; }, 10s))
      << "a resume while the door is open must pause again";
  std::this_thread::sleep_for(1s);
  const std::int64_t t_c = now_us();
  const json at = rpc->result("sim.truth", {{"at_host_us", {t_a, t_b, t_c}}})["at"];
  ASSERT_EQ(at.size(), 3U) << at.dump();
  for (std::size_t k = 1; k < 3; ++k) {
    ASSERT_TRUE(at[k]["flange"].is_array() && at[0]["flange"].is_array()) << at.dump();
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(at[k]["flange"][i].get<double>(), at[0]["flange"][i].get<double>(), 0.01)
          << "the robot moved while the door was open: " << at.dump();
    }
  }
  EXPECT_EQ(rpc->result("status")["run"]["state"], "paused");

  // Closing the door does not resume by itself; the operator does.
  ASSERT_TRUE(
      rpc->call("sim.plc.set", {{"input", "door_closed"}, {"closed", true}}).contains("result"));
  ASSERT_TRUE(
      eventually([&] { return rpc->result("status")["plc"].value("all_closed", false); }, 10s));
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(rpc->result("status")["run"]["state"], "paused") << "resumed without the operator";
  const json resumed = rpc->call("run.resume", {{"id", id}});
  ASSERT_TRUE(resumed.contains("result")) << resumed.dump();
  const json end = wait_run_end_unpaused(*rpc, id, 200s);
  ASSERT_FALSE(end.is_null()) << "the run did not end";
  EXPECT_EQ(end["to"], "done") << end.dump();
  EXPECT_EQ(rpc->result("runs.get", {{"id", id}})["samples"]["attained_poses"], 10);
  EXPECT_TRUE(eventually(
      [&] {
        const json o = outputs();
        return !o.value("test_running", true) && !o.value("alarm", true);
      },
      10s))
      << "done: outputs off: " << outputs().dump();
}

}  // namespace
}  // namespace cellbench::integration
