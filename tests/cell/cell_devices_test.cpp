// CellDevices inside a daemon (in-process, driven through the control socket) and cellbenchd as
// a process on a sim config: status sections, sim.truth, sim.fault, recording during a run, and
// `samples` notifications.
#include "cellbench/cell/cell_devices.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/daemon/control_client.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/run_manager.hpp"
#include "cellbench/daemon/storage.hpp"
#include "cellbench/test/temp_dir.hpp"

extern char** environ;  // NOLINT: POSIX

namespace {

namespace fs = std::filesystem;
using namespace cellbench;  // NOLINT(google-build-using-namespace)
using Clock = std::chrono::steady_clock;
using daemon::ControlClient;
using nlohmann::json;
using namespace std::chrono_literals;

bool wait_for(const std::function<bool()>& cond, double timeout_s = 60.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return cond();
}

/// A UDP port nothing is bound to right now (for a real-cell config on loopback).
int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

json sim_doc() {
  std::ifstream in(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json");
  std::ostringstream s;
  s << in.rdbuf();
  return json::parse(s.str());
}

json call(ControlClient& c, const std::string& method, const json& params = json::object()) {
  return json::parse(c.call(method, params.dump(), 30s));
}

class CellDevicesInDaemon : public ::testing::Test {
 protected:
  void SetUp() override {
    doc_ = sim_doc();
    doc_["daemon"]["state_dir"] = dir_.path().string();
  }
  void TearDown() override {
    if (devices_) devices_->stop();
    devices_.reset();
    daemon_.reset();
  }

  void start() {
    auto config = daemon::parse_config(doc_.dump(), "test.json", dir_.path());
    auto logger =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    daemon_ =
        std::make_unique<daemon::Daemon>(std::move(config), daemon::DaemonOptions{false, logger});
    devices_ = std::make_unique<cell::CellDevices>(*daemon_);
    devices_->start();
    daemon_->start();
  }

  ControlClient connect() {
    return ControlClient::connect_unix((dir_.path() / "cellbench.sock").string());
  }

  template <typename F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto fut = task.get_future();
    daemon_->post([&task] { task(); });
    return fut.get();
  }

  bool both_connected(ControlClient& c) {
    const json s = call(c, "status").at("result");
    return s.at("robot").at("connected").get<bool>() && s.at("tracker").at("connected").get<bool>();
  }

  test::TempDir dir_{"cb_cell"};
  json doc_;
  std::unique_ptr<daemon::Daemon> daemon_;
  std::unique_ptr<cell::CellDevices> devices_;
};

TEST_F(CellDevicesInDaemon, StatusShowsTheSimulatedRobotAndTrackerConnected) {
  start();
  auto c = connect();
  ASSERT_TRUE(wait_for([&] { return both_connected(c); }));
  const json s = call(c, "status").at("result");
  EXPECT_EQ(s["robot"]["problem"], "");
  EXPECT_EQ(s["tracker"]["problem"], "");
  EXPECT_TRUE(s["robot"]["eki"]["connected"].get<bool>());
  EXPECT_GT(s["robot"]["rsi"]["cycles"].get<int>(), 0);
  EXPECT_FALSE(s["robot"]["latest"].is_null());
  EXPECT_EQ(s["tracker"]["state"], "tracking");
  EXPECT_TRUE(s["tracker"]["tools"]["tcp_marker"]["visible"].get<bool>());
  EXPECT_TRUE(s["sim"]["krc"]["enabled"].get<bool>());
  EXPECT_EQ(s["sim"]["krc"]["rsi_state"], "running");
  EXPECT_GT(s["sim"]["tracker"]["tcp_port"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(devices_->time_scale(), 1.0);
  EXPECT_NE(devices_->sim(), nullptr);
}

TEST_F(CellDevicesInDaemon, SimTruthIsTheConfiguredGeometryAndMatchesTheTracker) {
  doc_["sim"]["time_scale"] = 3.0;
  start();
  auto c = connect();
  ASSERT_TRUE(wait_for([&] { return both_connected(c); }));
  // A frame seen by the port, and the truth at its host time.
  const auto f = devices_->tracker().latest("tcp_marker");
  ASSERT_TRUE(f && f->visible);
  const json r = call(c, "sim.truth", json{{"at_host_us", {f->t_host_us, 1}}}).at("result");
  const auto& truth = doc_["sim"]["truth"];
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(r["T_tracker_robot"]["q"][i].get<double>(),
                truth["T_tracker_robot"]["q"][i].get<double>(), 1e-6);
  }
  EXPECT_EQ(r["T_tracker_robot"]["t_mm"], truth["T_tracker_robot"]["t_mm"]);
  EXPECT_NEAR(r["p_flange_marker_mm"][2].get<double>(), 150.5, 1e-12);
  EXPECT_DOUBLE_EQ(r["time_scale"].get<double>(), 3.0);
  EXPECT_TRUE(r["imperfections"]["enabled"].get<bool>());
  EXPECT_EQ(r["joint_offsets_deg"].size(), 6U);
  // Host -> simulated time: t_sim = (t_host - epoch) * time_scale.
  const double t_sim_now = r["t_sim_s_now"];
  const double mapped =
      (r["t_host_us_now"].get<double>() - r["sim_epoch_host_us"].get<double>()) * 1e-6 * 3.0;
  EXPECT_NEAR(t_sim_now, mapped, 1e-5);
  ASSERT_EQ(r["at"].size(), 2U);
  const json& at = r["at"][0];
  ASSERT_FALSE(at["p_marker_robot_mm"].is_null()) << at.dump();
  EXPECT_EQ(at["flange"].size(), 6U);
  // The tracker's frame = T_tracker_robot * the true marker position (noise 0.01 mm, at rest).
  const auto& q = r["T_tracker_robot"]["q"];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  T.translation() =
      Eigen::Vector3d(r["T_tracker_robot"]["t_mm"][0], r["T_tracker_robot"]["t_mm"][1],
                      r["T_tracker_robot"]["t_mm"][2]);
  const Eigen::Vector3d p_robot(at["p_marker_robot_mm"][0], at["p_marker_robot_mm"][1],
                                at["p_marker_robot_mm"][2]);
  const Eigen::Vector3d seen(f->p_tracker_mm[0], f->p_tracker_mm[1], f->p_tracker_mm[2]);
  EXPECT_LT((T * p_robot - seen).norm(), 0.1);
  // A time long before the simulation started has no truth.
  EXPECT_TRUE(r["at"][1]["p_marker_robot_mm"].is_null());
  EXPECT_TRUE(r["at"][1].contains("error"));

  EXPECT_EQ(call(c, "sim.truth", json{{"at_host_us", "x"}})["error"]["code"], -32602);
  EXPECT_EQ(call(c, "sim.truth", json{{"at", json::array()}})["error"]["code"], -32602);
}

TEST_F(CellDevicesInDaemon, SimFaultsPauseTheLinksAndTheyRecover) {
  start();
  auto c = connect();
  ASSERT_TRUE(wait_for([&] { return both_connected(c); }));
  // Bad requests are refused with the reason; nothing is injected.
  for (const json& bad : {json{{"device", "tracker"}}, json{{"device", "plc"}, {"kind", "stall"}},
                          json{{"device", "tracker"}, {"kind", "drop"}},
                          json{{"device", "eki"}, {"kind", "drop"}, {"duration_s", 1}},
                          json{{"device", "tracker"}, {"kind", "stall"}, {"duration_s", -1}},
                          json{{"device", "rsi"}, {"kind", "stop"}, {"extra", 1}}}) {
    const json r = call(c, "sim.fault", bad);
    EXPECT_EQ(r["error"]["code"], -32602) << bad.dump() << " -> " << r.dump();
  }
  EXPECT_TRUE(both_connected(c));

  json r =
      call(c, "sim.fault", json{{"device", "tracker"}, {"kind", "stall"}, {"duration_s", 1.5}});
  ASSERT_TRUE(r.contains("result")) << r.dump();
  EXPECT_TRUE(wait_for([&] { return !devices_->tracker().connected(); }));
  EXPECT_TRUE(wait_for([&] { return devices_->tracker().connected(); }))
      << devices_->tracker().problem();

  r = call(c, "sim.fault", json{{"device", "eki"}, {"kind", "drop"}});
  ASSERT_TRUE(r.contains("result")) << r.dump();
  EXPECT_TRUE(wait_for([&] { return devices_->rsi_robot().stats().link_losses >= 1; }));
  EXPECT_TRUE(wait_for([&] { return devices_->robot().connected(); }))
      << devices_->robot().problem();

  r = call(c, "sim.fault", json{{"device", "rsi"}, {"kind", "stop"}, {"duration_s", 0.5}});
  ASSERT_TRUE(r.contains("result")) << r.dump();
  EXPECT_TRUE(wait_for([&] { return devices_->rsi_robot().stats().rsi_restarts >= 1; }));
  EXPECT_TRUE(wait_for([&] { return devices_->robot().connected(); }))
      << devices_->robot().problem();

  r = call(c, "sim.fault", json{{"device", "tracker"}, {"kind", "crc"}, {"count", 3}});
  ASSERT_TRUE(r.contains("result")) << r.dump();
  EXPECT_TRUE(wait_for([&] { return devices_->ndi_tracker().stats().link.crc_errors >= 3; }));
  EXPECT_TRUE(wait_for([&] { return both_connected(c); }));
}

TEST_F(CellDevicesInDaemon, RecordsRawSamplesOnlyWhileARunIsActive) {
  start();
  auto c = connect();
  ASSERT_TRUE(wait_for([&] { return both_connected(c); }));
  EXPECT_EQ(devices_->recording().robot_samples, 0U);
  const std::int64_t run =
      on_io([&] { return daemon_->runs().begin_run("test.pose", "{}", std::nullopt); });
  ASSERT_TRUE(wait_for([&] {
    const auto r = devices_->recording();
    return r.run_id == run && r.robot_samples >= 100 && r.tracker_samples >= 20;
  }));
  on_io([&] { return daemon_->runs().apply(daemon::RunEvent::kAbort, "test"); });
  ASSERT_TRUE(wait_for([&] { return devices_->recording().run_id == 0; }));
  daemon_->storage().flush();
  const auto robot_rows = daemon_->storage().count_robot_samples(run);
  const auto tracker_rows = daemon_->storage().count_tracker_samples(run);
  EXPECT_EQ(static_cast<std::uint64_t>(robot_rows), devices_->recording().robot_samples);
  EXPECT_EQ(static_cast<std::uint64_t>(tracker_rows), devices_->recording().tracker_samples);
  // Nothing more after the run ended.
  std::this_thread::sleep_for(200ms);
  daemon_->storage().flush();
  EXPECT_EQ(daemon_->storage().count_robot_samples(run), robot_rows);
  const auto rows = daemon_->storage().robot_samples(run);
  ASSERT_FALSE(rows.empty());
  EXPECT_GT(rows.front().t_host_us, 0);
  EXPECT_NEAR(rows.front().joints_deg[1], -80.0, 1.0);
}

TEST_F(CellDevicesInDaemon, SamplesNotificationsAtMostTenPerSecond) {
  start();
  auto c = connect();
  ASSERT_TRUE(wait_for([&] { return both_connected(c); }));
  ASSERT_TRUE(call(c, "subscribe", json{{"topics", {"samples"}}}).contains("result"));
  std::vector<json> got;
  const auto deadline = Clock::now() + 60s;
  while (got.size() < 12 && Clock::now() < deadline) {
    if (auto line = c.next_notification(1s)) {
      const json n = json::parse(*line);
      if (n["method"] == "samples") got.push_back(n["params"]);
    }
  }
  ASSERT_EQ(got.size(), 12U);
  for (std::size_t i = 1; i < got.size(); ++i) {
    EXPECT_GE(got[i]["t_host_us"].get<std::int64_t>() - got[i - 1]["t_host_us"].get<std::int64_t>(),
              100'000)
        << "more than 10 notifications per second";
  }
  const json& last = got.back();
  EXPECT_FALSE(last["robot"].is_null());
  EXPECT_EQ(last["robot"]["joints_deg"].size(), 6U);
  EXPECT_TRUE(last["tracker"].contains("tcp_marker"));
  EXPECT_TRUE(last["run_id"].is_null());
}

TEST(CellDevicesConfig, NoSimMethodsWithoutSimulatedDevices) {
  test::TempDir dir("cb_cell_real");
  json doc = sim_doc();
  doc["daemon"]["state_dir"] = dir.path().string();
  doc.erase("sim");  // a real cell whose devices are not there
  doc.erase("plc");
  doc["robot"]["rsi"]["port"] = free_udp_port();
  doc["robot"]["rsi"]["bind"] = "127.0.0.1";
  doc["robot"]["eki"]["port"] = 1;  // nothing listens: EKI keeps reconnecting
  doc["tracker"]["port"] = 1;
  auto config = daemon::parse_config(doc.dump(), "test.json", dir.path());
  auto logger =
      std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
  daemon::Daemon d(std::move(config), daemon::DaemonOptions{false, logger});
  cell::CellDevices devices(d);
  devices.start();
  d.start();
  auto c = ControlClient::connect_unix((dir.path() / "cellbench.sock").string());
  EXPECT_EQ(call(c, "sim.truth")["error"]["code"], -32601);
  const json s = call(c, "status")["result"];
  EXPECT_FALSE(s["robot"]["connected"].get<bool>());
  EXPECT_NE(s["robot"]["problem"].get<std::string>(), "");
  EXPECT_FALSE(s["tracker"]["connected"].get<bool>());
  EXPECT_FALSE(s["sim"]["krc"]["enabled"].get<bool>());
  EXPECT_EQ(devices.sim(), nullptr);
  // A move without a link ends at once with kLinkLost (on the driver thread).
  std::promise<daemon::MoveOutcome> p;
  kuka::MoveCommand cmd;
  cmd.target = {1000.0, 0.0, 1000.0, 0.0, 90.0, 0.0};
  devices.robot().move(cmd, [&](const daemon::MoveOutcome& o) { p.set_value(o); });
  auto f = p.get_future();
  ASSERT_EQ(f.wait_for(30s), std::future_status::ready);
  EXPECT_EQ(f.get().kind, daemon::MoveOutcome::Kind::kLinkLost);
  devices.stop();
}

/// cellbenchd as a process on a generated sim config.
TEST(CellbenchdProcess, StatusShowsRobotAndTrackerConnected) {
  test::TempDir dir("cb_cell_proc");
  json doc = sim_doc();
  doc["daemon"]["state_dir"] = dir.path().string();
  doc["sim"]["time_scale"] = 2.0;
  const std::string cfg = dir.write("sim.json", doc.dump(2));
  std::vector<std::string> argv{CELLBENCHD, "--config", cfg};
  std::vector<char*> cargs;
  for (auto& a : argv) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, cargs[0], &actions, nullptr, cargs.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  const fs::path sock = dir.path() / "cellbench.sock";
  std::optional<ControlClient> c;
  ASSERT_TRUE(wait_for([&] {
    try {
      c.emplace(ControlClient::connect_unix(sock.string()));
      return true;
    } catch (const daemon::ControlClientError&) {
      return false;
    }
  }));
  bool ok = wait_for([&] {
    const json s = call(*c, "status")["result"];
    return s["robot"]["connected"].get<bool>() && s["tracker"]["connected"].get<bool>();
  });
  const json s = call(*c, "status")["result"];
  EXPECT_TRUE(ok) << s.dump();
  EXPECT_DOUBLE_EQ(s["tracker"]["frame_rate_hz"].get<double>(), 120.0);
  EXPECT_DOUBLE_EQ(s["sim"]["time_scale"].get<double>(), 2.0);
  EXPECT_TRUE(call(*c, "sim.truth").contains("result"));
  c.reset();
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "clean shutdown";
}

}  // namespace
