// CellInterlocks in a daemon running in-process with the simulated PLC: the on_open/on_close hooks
// the orchestrator connects, all_closed(), outputs following set_run_state(), the `plc` status
// section and the sim.plc.* methods over the control socket, a hung PLC counting as open.
#include "cellbench/interlocks/cell_interlocks.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/daemon/control_client.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/run_manager.hpp"
#include "cellbench/daemon/run_state_machine.hpp"
#include "cellbench/sim_plc/sim_plc.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::ControlClient;
using cellbench::daemon::Daemon;
using cellbench::interlocks::CellInterlocks;
using nlohmann::json;
using namespace std::chrono_literals;

constexpr auto kWait = 30s;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// What the hooks saw, for the test thread to wait on.
class Hooks {
 public:
  void opened(const std::string& reason) {
    std::lock_guard lock(mutex_);
    opens_.push_back(reason);
    cv_.notify_all();
  }
  void closed() {
    std::lock_guard lock(mutex_);
    ++closes_;
    cv_.notify_all();
  }
  /// Waits until at least `n` openings; returns the n-th reason ("" on timeout).
  std::string wait_open(std::size_t n) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, kWait, [&] { return opens_.size() >= n; })) return "";
    return opens_[n - 1];
  }
  bool wait_close(int n) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, kWait, [&] { return closes_ >= n; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::string> opens_;
  int closes_ = 0;
};

class CellInterlocksTest : public ::testing::Test {
 protected:
  CellInterlocksTest() : dir_("cb_plc") {
    doc_ = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json"));
    doc_["daemon"]["state_dir"] = dir_.path().string();
    doc_["plc"]["poll_ms"] = 20;
    doc_["plc"]["modbus"]["timeout_ms"] = 200;
    doc_["plc"]["reconnect_ms"] = {{"min", 20}, {"max", 200}};
  }
  ~CellInterlocksTest() override {
    if (daemon_) {
      daemon_->request_stop();
      daemon_->wait();
    }
    interlocks_.reset();
    daemon_.reset();
  }

  void start(bool start_interlocks = true) {
    auto config = cellbench::daemon::parse_config(doc_.dump(), "test.json", dir_.path());
    auto logger =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    daemon_ = std::make_unique<Daemon>(std::move(config),
                                       cellbench::daemon::DaemonOptions{false, logger});
    interlocks_ = std::make_unique<CellInterlocks>(*daemon_);
    interlocks_->on_open([this](const std::string& reason) { hooks_.opened(reason); });
    interlocks_->on_close([this] { hooks_.closed(); });
    daemon_->start();
    if (start_interlocks) interlocks_->start();
  }

  /// Runs `f` on the daemon's io thread and waits for it.
  template <typename F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto fut = task.get_future();
    daemon_->post([&task] { task(); });
    return fut.get();
  }

  json call(const std::string& method, const json& params) {
    auto client = ControlClient::connect_unix((dir_.path() / "cellbench.sock").string());
    return json::parse(client.call(method, params.dump()));
  }

  cellbench::test::TempDir dir_;
  json doc_;
  Hooks hooks_;
  std::unique_ptr<Daemon> daemon_;
  std::unique_ptr<CellInterlocks> interlocks_;
};

TEST_F(CellInterlocksTest, EachInputOpensTheHookAndClosesAgain) {
  start();
  ASSERT_TRUE(hooks_.wait_close(1)) << "the simulated cell starts healthy";
  EXPECT_TRUE(interlocks_->all_closed());
  EXPECT_EQ(interlocks_->open_reason(), "");
  ASSERT_NE(interlocks_->sim(), nullptr);
  int closes = 1;
  std::size_t opens = 0;
  for (const std::string input : {"door_closed", "estop_healthy", "robot_ready"}) {
    const json r = call("sim.plc.set", {{"input", input}, {"closed", false}});
    ASSERT_TRUE(r.contains("result")) << r.dump();
    EXPECT_EQ(hooks_.wait_open(++opens), input + " open");
    EXPECT_FALSE(interlocks_->all_closed());
    const json st = call("status", json::object()).at("result").at("plc");
    EXPECT_EQ(st.at("all_closed"), false) << st.dump();
    EXPECT_EQ(st.at("inputs").at(input), false) << st.dump();
    EXPECT_EQ(st.at("open_reason"), input + " open");
    const json sim = call("sim.plc.get", json::object()).at("result");
    EXPECT_EQ(sim.at("inputs").at(input), false);
    call("sim.plc.set", {{"input", input}, {"closed", true}});
    ASSERT_TRUE(hooks_.wait_close(++closes));
    EXPECT_TRUE(interlocks_->all_closed());
  }
}

// The wiring docs/deployment.md gives the orchestrator, with the run manager of a real daemon: an
// interlock opening mid-move stops the robot on the poller thread and pauses the run; the run
// stays paused after the interlock closes until an operator resumes it.
TEST_F(CellInterlocksTest, OpeningMidMoveStopsAndPausesUntilTheOperatorResumes) {
  using cellbench::daemon::RunEvent;
  using cellbench::daemon::RunState;
  std::atomic<int> stops{0};
  auto config = cellbench::daemon::parse_config(doc_.dump(), "test.json", dir_.path());
  auto logger =
      std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
  daemon_ =
      std::make_unique<Daemon>(std::move(config), cellbench::daemon::DaemonOptions{false, logger});
  interlocks_ = std::make_unique<CellInterlocks>(*daemon_);
  interlocks_->on_open([this, &stops](const std::string& reason) {
    ++stops;  // robot_port.stop() in the orchestrator
    daemon_->post([this, reason] {
      if (daemon_->runs().active()) {
        daemon_->runs().apply(RunEvent::kPause, "interlock open: " + reason);
      }
    });
    hooks_.opened(reason);
  });
  interlocks_->on_close([this] { hooks_.closed(); });
  daemon_->start();
  interlocks_->start();
  ASSERT_TRUE(hooks_.wait_close(1));

  const auto id = on_io([this] {
    const auto run = daemon_->runs().begin_run("test.pose", "{}", daemon_->config_snapshot_id());
    daemon_->runs().apply(RunEvent::kConnected);
    return run;
  });
  interlocks_->set_run_state(true, false);
  ASSERT_TRUE(interlocks_->sim()->wait_coil(0, true, kWait));
  const int stops_before = stops.load();

  call("sim.plc.set", {{"input", "door_closed"}, {"closed", false}});
  EXPECT_EQ(hooks_.wait_open(1), "door_closed open");
  EXPECT_EQ(stops.load(), stops_before + 1) << "stopped before the pause was even posted";
  const auto state_of_run = [this] {
    return on_io([this] { return daemon_->runs().current()->state; });
  };
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while (state_of_run() != RunState::kPaused && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);  // polling a condition, bounded by the deadline
  }
  ASSERT_EQ(state_of_run(), RunState::kPaused);
  const json run = call("runs.get", {{"id", id}}).at("result");
  EXPECT_EQ(run.at("transitions").back().at("note"), "interlock open: door_closed open")
      << run.dump();

  call("sim.plc.set", {{"input", "door_closed"}, {"closed", true}});
  ASSERT_TRUE(hooks_.wait_close(2));
  EXPECT_EQ(state_of_run(), RunState::kPaused) << "closing does not resume by itself";
  const json resumed = call("run.resume", json::object());
  ASSERT_TRUE(resumed.contains("result")) << resumed.dump();
  EXPECT_EQ(resumed.at("result").at("state"), "moving");
}

TEST_F(CellInterlocksTest, OutputsFollowTheRunState) {
  start();
  ASSERT_TRUE(hooks_.wait_close(1));
  auto* plc = interlocks_->sim();
  ASSERT_NE(plc, nullptr);
  interlocks_->set_run_state(true, false);
  EXPECT_TRUE(plc->wait_coil(0, true, kWait));
  EXPECT_FALSE(plc->coil(1));
  interlocks_->set_run_state(false, true);
  EXPECT_TRUE(plc->wait_coil(0, false, kWait));
  EXPECT_TRUE(plc->wait_coil(1, true, kWait));
  const json outputs = call("sim.plc.get", json::object()).at("result").at("outputs");
  EXPECT_EQ(outputs, json({{"test_running", false}, {"alarm", true}}));
}

TEST_F(CellInterlocksTest, HungPlcIsOpenAndRecovers) {
  start();
  ASSERT_TRUE(hooks_.wait_close(1));
  call("sim.plc.freeze", {{"frozen", true}});
  const std::string reason = hooks_.wait_open(1);
  EXPECT_EQ(reason.rfind("PLC link down", 0), 0U) << reason;
  EXPECT_FALSE(interlocks_->all_closed());
  const json st = call("status", json::object()).at("result").at("plc");
  EXPECT_EQ(st.at("connected"), false) << st.dump();
  EXPECT_TRUE(st.at("inputs").at("door_closed").is_null()) << "unknown while the link is down";
  call("sim.plc.freeze", {{"frozen", false}});
  ASSERT_TRUE(hooks_.wait_close(2));
  EXPECT_TRUE(interlocks_->all_closed());
}

TEST_F(CellInterlocksTest, OpenBeforeStartAndBadSimRequests) {
  start(false);
  EXPECT_FALSE(interlocks_->all_closed()) << "fail safe: open until polled";
  const json st = call("status", json::object()).at("result").at("plc");
  EXPECT_EQ(st.at("started"), false);
  EXPECT_EQ(call("sim.plc.set", {{"input", "door"}, {"closed", true}}).at("error").at("code"),
            -32602);
  EXPECT_EQ(call("sim.plc.set", {{"input", "door_closed"}}).at("error").at("code"), -32602);
  EXPECT_EQ(call("sim.plc.freeze", {{"frozen", 1}}).at("error").at("code"), -32602);
  EXPECT_EQ(call("sim.plc.get", {{"x", 1}}).at("error").at("code"), -32602);
}

TEST_F(CellInterlocksTest, ActiveLowInputInTheSimulatedPlc) {
  doc_["plc"]["inputs"] = {
      {"door_closed", {{"table", "coil"}, {"address", 12}, {"active_low", true}}}};
  start();
  ASSERT_TRUE(hooks_.wait_close(1));
  EXPECT_FALSE(interlocks_->sim()->coil(12)) << "active low: closed reads 0";
  call("sim.plc.set", {{"input", "door_closed"}, {"closed", false}});
  EXPECT_EQ(hooks_.wait_open(1), "door_closed open");
  EXPECT_TRUE(interlocks_->sim()->coil(12));
}

TEST_F(CellInterlocksTest, WithoutAPlcSectionNothingIsMonitored) {
  doc_.erase("plc");
  doc_["sim"]["plc"]["enabled"] = false;
  start();
  EXPECT_FALSE(interlocks_->enabled());
  EXPECT_TRUE(interlocks_->all_closed());
  EXPECT_EQ(interlocks_->sim(), nullptr);
  const json st = call("status", json::object()).at("result").at("plc");
  EXPECT_EQ(st, json({{"enabled", false}, {"all_closed", true}}));
  EXPECT_EQ(call("sim.plc.get", json::object()).at("error").at("code"), -32601);
}

}  // namespace
