// RunOrchestrator against a kinematic fake cell, driven through the control socket of an
// in-process daemon.
#include "cellbench/orchestrator/run_orchestrator.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <sys/resource.h>

#include <csignal>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "cellbench/daemon/config_error.hpp"
#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/daemon/control_client.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/storage.hpp"
#include "cellbench/test/temp_dir.hpp"
#include "fake_cell.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::ControlClient;
using cellbench::daemon::Daemon;
using cellbench::orchestrator::OrchestratorOptions;
using cellbench::orchestrator::RunOrchestrator;
using cellbench::test::FakeCell;
using cellbench::test::FakeCellTruth;
using nlohmann::json;
using namespace std::chrono_literals;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool wait_for(const std::function<bool()>& pred, std::chrono::seconds timeout = 60s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

class Orchestration : public ::testing::Test {
 protected:
  void SetUp() override {
    doc_ = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json"));
    doc_["daemon"]["state_dir"] = dir_.path().string();
    doc_["run"] = {{"settling", {{"tolerance_mm", 0.02}, {"window_s", 0.1}, {"timeout_s", 20}}},
                   {"measure_window_s", 0.1},
                   {"dwell_s", 0.1},
                   {"settle_dwell_s", 0.3},
                   {"calibration", {{"poses", 10}}},
                   {"validation", {{"poses", 6}, {"tolerance_mm", 0.03}}}};
  }

  void TearDown() override { shutdown(); }

  void start(const FakeCellTruth& truth = {}) {
    auto config = cellbench::daemon::parse_config(doc_.dump(), "test.json", dir_.path());
    OrchestratorOptions options = OrchestratorOptions::from_config(config);
    options.time_scale = 1.0;
    logger_ =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    daemon_ = std::make_unique<Daemon>(std::move(config),
                                       cellbench::daemon::DaemonOptions{false, logger_});
    cell_ = std::make_unique<FakeCell>(truth);
    orch_ = std::make_unique<RunOrchestrator>(*daemon_, cell_->robot(), cell_->tracker(), options);
    if (start_hook_) start_hook_();
    daemon_->start();
    orch_->start();
    client_.emplace(ControlClient::connect_unix((dir_.path() / "cellbench.sock").string()));
  }

  void shutdown() {
    client_.reset();
    if (orch_) orch_->stop();
    if (daemon_) {
      daemon_->request_stop();
      daemon_->wait();
    }
    orch_.reset();
    daemon_.reset();
    cell_.reset();
  }

  json call(const std::string& method, const json& params = json::object()) {
    return json::parse(client_->call(method, params.dump(), 30s));
  }
  json result(const std::string& method, const json& params = json::object()) {
    const json r = call(method, params);
    EXPECT_TRUE(r.contains("result")) << method << " " << params.dump() << " -> " << r.dump();
    return r.value("result", json());
  }
  static int code(const json& r) { return r.contains("error") ? r["error"].value("code", 0) : 0; }

  json run(std::int64_t id) { return result("runs.get", {{"id", id}}); }
  std::string state(std::int64_t id) { return run(id).value("state", ""); }

  /// Waits for the run to reach `wanted` (or any terminal state when "terminal").
  std::string wait_state(std::int64_t id, const std::string& wanted,
                         std::chrono::seconds timeout = 90s) {
    std::string s;
    wait_for(
        [&] {
          s = state(id);
          if (wanted == "terminal") return s == "done" || s == "aborted" || s == "failed";
          return s == wanted;
        },
        timeout);
    return s;
  }

  json truth_calibration(const FakeCellTruth& t) const {
    const auto& q = t.q_tracker_robot;
    return {{"q_tracker_robot", {q.w(), q.x(), q.y(), q.z()}},
            {"t_tracker_robot_mm",
             {t.t_tracker_robot_mm.x(), t.t_tracker_robot_mm.y(), t.t_tracker_robot_mm.z()}},
            {"p_flange_tool_mm",
             {t.p_flange_marker_mm.x(), t.p_flange_marker_mm.y(), t.p_flange_marker_mm.z()}}};
  }

  std::string notes(std::int64_t id) {
    std::string all;
    const json rec = run(id);
    for (const auto& t : rec["transitions"]) {
      all += t.value("event", "") + ":" + t.value("note", "") + "\n";
    }
    if (std::getenv("CB_DEBUG")) std::cerr << rec["transitions"].dump(1) << "\n";
    return all;
  }

  cellbench::test::TempDir dir_{"cb_orch"};
  json doc_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<Daemon> daemon_;
  std::unique_ptr<FakeCell> cell_;
  std::unique_ptr<RunOrchestrator> orch_;
  std::optional<ControlClient> client_;
  std::function<void()> start_hook_;
};

TEST_F(Orchestration, TestsNeedACalibrationAndOneRunAtATime) {
  start();
  json r = call("test.start", {{"test", "pose"}});
  EXPECT_EQ(code(r), -32013) << r.dump();
  EXPECT_NE(r["error"].value("message", "").find("no calibration: run calibrate first"),
            std::string::npos);
  EXPECT_EQ(code(call("calibrate", {{"kind", "tool"}})), -32013);
  EXPECT_EQ(code(call("calibrate", {{"kind", "validate"}})), -32013);
  EXPECT_EQ(result("calibration.get")["calibration"], nullptr);

  EXPECT_EQ(code(call("test.start", {{"test", "bogus"}})), -32602);
  EXPECT_EQ(code(call("test.start", {{"test", "pose"}, {"cycles", 0}})), -32602);
  EXPECT_EQ(code(call("test.start", {{"test", "pose"}, {"velocity_percent", 120}})), -32602);
  EXPECT_EQ(code(call("calibrate", {{"kind", "wrist"}})), -32602);
  EXPECT_EQ(code(call("calibrate", {{"kind", "base"}, {"poses", 3}})), -32602);
  EXPECT_EQ(code(call("calibration.set", {{"q_tracker_robot", {0, 0, 0, 0}},
                                          {"t_tracker_robot_mm", {0, 0, 0}},
                                          {"p_flange_tool_mm", {0, 0, 0}}})),
            -32602);

  const json set = result("calibration.set", truth_calibration(cell_->truth()));
  ASSERT_TRUE(set.contains("id"));
  const json got = result("calibration.get");
  EXPECT_EQ(got["id"], set["id"]);
  EXPECT_EQ(got["kind"], "manual");

  const std::int64_t id = result("test.start", {{"test", "pose"}, {"cycles", 50}})["run_id"];
  r = call("test.start", {{"test", "pose"}});
  EXPECT_EQ(code(r), -32012) << r.dump();
  EXPECT_EQ(code(call("calibrate", {{"kind", "base"}})), -32012);
  EXPECT_EQ(code(call("calibration.set", truth_calibration(cell_->truth()))), -32012);
  const json status = result("status");
  EXPECT_EQ(status["orchestrator"]["busy"], true);
  EXPECT_EQ(status["orchestrator"]["run_id"], id);

  result("run.abort", {{"id", id}});
  EXPECT_EQ(wait_state(id, "terminal"), "aborted");
  // The orchestrator accepts a new run once the aborted one has been wrapped up.
  ASSERT_TRUE(wait_for([&] { return result("status")["orchestrator"]["busy"] == false; }));
  EXPECT_TRUE(run(id)["results"].contains("summary"));
  EXPECT_EQ(run(id)["calibration"]["id"], set["id"]);
}

TEST_F(Orchestration, PoseTestApMatchesTheInjectedError) {
  FakeCellTruth truth;
  truth.flange_error_mm = Eigen::Vector3d(0.30, -0.20, 0.10);
  start(truth);
  result("calibration.set", truth_calibration(truth));
  const std::int64_t id = result("test.start", {{"test", "pose"}, {"cycles", 3}})["run_id"];
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  const json rec = run(id);
  const json& ch = rec["results"]["characteristics"];
  ASSERT_EQ(ch["poses"].size(), 5u) << ch.dump();
  for (const auto& p : ch["poses"]) {
    EXPECT_EQ(p["n"], 3);
    EXPECT_NEAR(p["AP_x"].get<double>(), 0.30, 0.01) << p.dump();
    EXPECT_NEAR(p["AP_y"].get<double>(), -0.20, 0.01) << p.dump();
    EXPECT_NEAR(p["AP_z"].get<double>(), 0.10, 0.01) << p.dump();
    EXPECT_NEAR(p["AP_p"].get<double>(), truth.flange_error_mm.norm(), 0.01);
    EXPECT_LT(p["RP_l"].get<double>(), 0.05);
  }
  EXPECT_EQ(ch["has_orientation"], false);
  EXPECT_EQ(ch["test"], "pose");
  const json& summary = rec["results"]["summary"];
  EXPECT_EQ(summary["test"], "pose");
  EXPECT_EQ(summary["cycles"], 3);
  EXPECT_EQ(summary["poses"], 15);
  EXPECT_EQ(summary["time_scale"], 1.0);
  EXPECT_TRUE(rec["results"].contains("alarms"));
  EXPECT_TRUE(rec["results"].contains("latency"));
  ASSERT_TRUE(wait_for([&] { return run(id)["samples"]["attained_poses"] == 15; }));
  // The state machine went through moving, settling and measuring for every pose.
  int measured = 0;
  for (const auto& t : rec["transitions"]) measured += t["event"] == "measured" ? 1 : 0;
  EXPECT_EQ(measured, 14);  // the 15th measurement completes the program
}

TEST_F(Orchestration, JointCalibrationRecoversTheTruth) {
  FakeCellTruth truth;
  start(truth);
  const std::int64_t id = result("calibrate", {{"kind", "joint"}, {"poses", 12}})["run_id"];
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  const json got = result("calibration.get");
  ASSERT_FALSE(got["calibration"].is_null());
  EXPECT_EQ(got["run_id"], id);
  const auto& c = got["calibration"];
  const Eigen::Quaterniond q(
      c["q_tracker_robot"][0].get<double>(), c["q_tracker_robot"][1].get<double>(),
      c["q_tracker_robot"][2].get<double>(), c["q_tracker_robot"][3].get<double>());
  EXPECT_LT(q.angularDistance(truth.q_tracker_robot), 1e-4);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c["t_tracker_robot_mm"][i].get<double>(), truth.t_tracker_robot_mm(i), 0.05);
    EXPECT_NEAR(c["p_flange_tool_mm"][i].get<double>(), truth.p_flange_marker_mm(i), 0.05);
  }
  const json rec = run(id);
  EXPECT_EQ(rec["calibration"]["id"], got["id"]);
  EXPECT_TRUE(rec["results"].contains("calibration"));
  EXPECT_EQ(rec["results"]["summary"]["poses"], 12);
}

TEST_F(Orchestration, PauseStopsTheRobotResumeContinuesAbortEnds) {
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  const std::int64_t id = result("test.start", {{"test", "pose"}, {"cycles", 50}})["run_id"];
  ASSERT_TRUE(wait_for([&] { return cell_->moves() >= 3; }));
  const int stops_before = cell_->stops();
  const json p = result("run.pause", {{"id", id}});
  EXPECT_EQ(p["state"], "paused");
  EXPECT_GT(cell_->stops(), stops_before);
  // While paused no new motion is commanded (the worker is waiting for resume).
  const int moves_paused = cell_->moves();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(cell_->moves(), moves_paused);
  EXPECT_EQ(state(id), "paused");

  const json r = result("run.resume", {{"id", id}});
  EXPECT_EQ(r["state"], "moving");
  ASSERT_TRUE(wait_for([&] { return cell_->moves() > moves_paused + 2; }));
  const int stops_resumed = cell_->stops();
  result("run.abort", {{"id", id}});
  EXPECT_EQ(wait_state(id, "terminal"), "aborted");
  EXPECT_GT(cell_->stops(), stops_resumed);
}

TEST_F(Orchestration, TrackerLinkLossPausesAndAutoResumes) {
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  const std::int64_t id = result("test.start", {{"test", "pose"}, {"cycles", 3}})["run_id"];
  ASSERT_TRUE(wait_for([&] { return cell_->moves() >= 4; }));
  cell_->set_tracker_connected(false);
  ASSERT_EQ(wait_state(id, "paused"), "paused");
  EXPECT_NE(notes(id).find("tracker"), std::string::npos) << notes(id);
  cell_->set_tracker_connected(true);
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  EXPECT_NE(notes(id).find("resume:links restored"), std::string::npos) << notes(id);
  EXPECT_EQ(run(id)["results"]["summary"]["poses"], 15);
}

TEST_F(Orchestration, RobotLinkLossWithoutAutoResumeWaitsForTheOperator) {
  doc_["run"]["auto_resume"] = false;
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  const std::int64_t id = result("test.start", {{"test", "distance"}, {"cycles", 2}})["run_id"];
  ASSERT_TRUE(wait_for([&] { return cell_->moves() >= 2; }));
  cell_->set_robot_connected(false);
  ASSERT_EQ(wait_state(id, "paused"), "paused");
  cell_->set_robot_connected(true);
  std::this_thread::sleep_for(800ms);  // longer than the link must be stable to auto-resume
  EXPECT_EQ(state(id), "paused");
  result("run.resume", {{"id", id}});
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  const json ch = run(id)["results"]["characteristics"];
  ASSERT_EQ(ch["distance"].size(), 1u) << ch.dump();
  EXPECT_EQ(ch["distance"][0]["from"], "P2");
}

TEST_F(Orchestration, AnOpenInterlockStopsAndHoldsTheRun) {
  std::atomic<bool> open{false};
  std::atomic<int> running_reports{0};
  start_hook_ = [&] {
    orch_->set_motion_permit([&open] { return open ? std::string("door_closed open") : ""; });
    orch_->on_run_state([&](bool running, bool) {
      if (running) ++running_reports;
    });
  };
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  const std::int64_t id = result("test.start", {{"test", "distance"}, {"cycles", 2}})["run_id"];
  ASSERT_TRUE(wait_for([&] { return cell_->moves() >= 2; }));
  const int stops = cell_->stops();
  open = true;
  orch_->interlock_open("door_closed open");
  ASSERT_EQ(wait_state(id, "paused"), "paused");
  EXPECT_GT(cell_->stops(), stops);
  // The pause note is the interlock's, or the stopped motion's when the robot reported the stop
  // before the interlock's pause was applied.
  const auto pauses = [&] {
    const std::string n = notes(id);
    int k = 0;
    for (auto p = n.find("\npause:"); p != std::string::npos; p = n.find("\npause:", p + 1)) ++k;
    return k;
  };
  EXPECT_EQ(pauses(), 1) << notes(id);
  // Resumed while the door is still open: no motion, paused again by the motion permit.
  const int moves = cell_->moves();
  result("run.resume", {{"id", id}});
  ASSERT_TRUE(wait_for([&] { return pauses() == 2; })) << notes(id);
  EXPECT_NE(notes(id).rfind("pause:interlock open: door_closed open"), std::string::npos);
  EXPECT_EQ(wait_state(id, "paused"), "paused");
  EXPECT_EQ(cell_->moves(), moves);
  open = false;
  result("run.resume", {{"id", id}});
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  EXPECT_GT(running_reports.load(), 0);
}

TEST_F(Orchestration, ControllerErrorFailsTheRun) {
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  cell_->set_move_error("KSS01234 workspace exceeded");
  const std::int64_t id = result("test.start", {{"test", "pose"}, {"cycles", 2}})["run_id"];
  ASSERT_EQ(wait_state(id, "terminal"), "failed");
  EXPECT_NE(notes(id).find("KSS01234 workspace exceeded"), std::string::npos) << notes(id);
}

// A program transition (here "arrived") that cannot be stored pauses the run naming storage, as
// data that cannot be stored does, instead of failing it; the run resumes by itself and
// completes once the database can grow again. The database's files are kept from growing with
// RLIMIT_FSIZE on this process, set the moment the fake robot reaches its 4th target, before
// the orchestrator applies "arrived".
TEST_F(Orchestration, ATransitionThatCannotBeStoredPausesAndTheRunCompletes) {
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_xfsz = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  const fs::path wal = dir_.path() / "cellbench.db-wal";
  std::atomic<bool> limited{false};
  cell_->set_on_reached([&](int n) {
    if (n != 4) return;
    std::error_code ec;
    const auto size = fs::file_size(wal, ec);
    const rlimit tight{static_cast<rlim_t>(ec ? 0 : size), old.rlim_max};
    limited = ::setrlimit(RLIMIT_FSIZE, &tight) == 0;
  });
  const std::int64_t id = result("test.start", {{"test", "pose"}, {"cycles", 2}})["run_id"];
  ASSERT_TRUE(wait_for([&] { return limited.load(); }, 30s)) << "the limit was not set";
  std::string st;
  const bool paused = wait_for(
      [&] {
        const json s = result("status");
        st = s.value("run", json::object()).value("state", "");
        return st == "paused";
      },
      30s);
  const json storage = result("status")["storage"];
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);  // the database can grow again
  ASSERT_TRUE(paused) << "the run is " << st << ", storage " << storage.dump();
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  std::signal(SIGXFSZ, old_xfsz);
  // The pause itself could not be stored (its reason says so in the log); the resume is.
  EXPECT_NE(notes(id).find("resume:links restored"), std::string::npos) << notes(id);
  EXPECT_EQ(run(id)["results"]["summary"]["poses"], 10) << notes(id);
}

TEST_F(Orchestration, LinearPathTestReportsPathCharacteristics) {
  FakeCellTruth truth;
  truth.flange_error_mm = Eigen::Vector3d(0.0, 0.0, 0.2);
  truth.move_speed_mm_s = 1500.0;
  start(truth);
  result("calibration.set", truth_calibration(truth));
  const std::int64_t id = result("test.start", {{"test", "path"}, {"cycles", 2}})["run_id"];
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  const json rec = run(id);
  const json& ch = rec["results"]["characteristics"];
  ASSERT_TRUE(ch.contains("AT_p")) << ch.dump();
  // P2 -> P4 runs along (1,1,1)/sqrt(3): AT is the offset's component across the path.
  EXPECT_NEAR(ch["AT_p"].get<double>(), 0.2 * std::sqrt(2.0 / 3.0), 0.02);
  EXPECT_EQ(ch["command"]["type"], "line");
  EXPECT_EQ(rec["results"]["path_metrics"].size(), 2u);  // the recorded P2->P4 of each cycle
}

TEST_F(Orchestration, ValidationRunPassesWithAnExactCalibration) {
  start();
  result("calibration.set", truth_calibration(cell_->truth()));
  const std::int64_t id = result("calibrate", {{"kind", "validate"}})["run_id"];
  ASSERT_EQ(wait_state(id, "terminal"), "done") << notes(id);
  const json v = run(id)["results"]["validation"];
  ASSERT_EQ(v["poses"].size(), 6u) << v.dump();
  EXPECT_EQ(v["pass"], true) << v.dump();
  EXPECT_TRUE(v.contains("path"));
}

TEST(RunConfig, SectionIsValidatedWithKeyPaths) {
  json doc = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json"));
  doc["daemon"]["state_dir"] = "/tmp/cb_orch_cfg_unused";
  doc["run"] = {{"settling", {{"tolerance", 0.1}, {"window_s", -1}}},
                {"auto_resume", "yes"},
                {"calibration", {{"poses", 3}}}};
  try {
    (void)cellbench::daemon::parse_config(doc.dump(), "bad.json", "/tmp");
    FAIL() << "accepted a bad run section";
  } catch (const cellbench::daemon::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run.settling.tolerance: unknown key"), std::string::npos) << what;
    EXPECT_NE(what.find("run.settling.window_s"), std::string::npos) << what;
    EXPECT_NE(what.find("run.auto_resume"), std::string::npos) << what;
    EXPECT_NE(what.find("run.calibration.poses"), std::string::npos) << what;
  }
  doc["run"] = {{"measure_window_s", 2.5}, {"auto_resume", false}};
  const auto c = cellbench::daemon::parse_config(doc.dump(), "ok.json", "/tmp");
  EXPECT_EQ(c.run.measure_window_s, 2.5);
  EXPECT_FALSE(c.run.auto_resume);
  EXPECT_EQ(c.run.settling.window_s, 0.5);
}

}  // namespace
