// `cellbench results` and `cellbench export` (daemon method runs.export) against a real cellbenchd
// started on a state directory prefilled through the Storage API. The exported pose data is read
// back by `cellbench iso9283 pose`, the sample files are parsed and compared with what was stored.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/control_client.hpp"
#include "cellbench/daemon/storage.hpp"
#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

extern char** environ;  // NOLINT: POSIX

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::AttainedPose;
using cellbench::daemon::ControlClient;
using cellbench::daemon::RobotSample;
using cellbench::daemon::Storage;
using cellbench::daemon::StorageOptions;
using cellbench::daemon::TrackerSample;
using cellbench::test::run_process;
using cellbench::test::TempDir;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kDaemon = CELLBENCHD;
const std::string kCli = CELLBENCH_CLI;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Data lines of a CSV file (no comments), split into fields; the header first.
std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string field; std::getline(s, field, ',');) f.push_back(field);
    rows.push_back(std::move(f));
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

/// A cellbenchd child process; killed by the destructor if still running.
class DaemonProcess {
 public:
  explicit DaemonProcess(std::vector<std::string> args) {
    args.insert(args.begin(), kDaemon);
    std::vector<char*> cargs;
    for (auto& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    EXPECT_EQ(posix_spawn(&pid_, cargs[0], &actions, nullptr, cargs.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;
  ~DaemonProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }

  /// Waits (60 s deadline) until the socket accepts connections.
  static std::optional<ControlClient> connect(const std::string& socket) {
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline) {
      try {
        return ControlClient::connect_unix(socket);
      } catch (const cellbench::daemon::ControlClientError&) {
        std::this_thread::sleep_for(10ms);  // polling a condition, bounded by the deadline
      }
    }
    return std::nullopt;
  }

 private:
  pid_t pid_ = -1;
};

struct Pose {
  std::string name;
  std::string direction;
  std::array<double, 3> cmd;
};

class DaemonRunsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    prefill();
    daemon_.emplace(std::vector<std::string>{"--state-dir", (tmp_.path() / "state").string(),
                                             "--socket", socket()});
    client_ = DaemonProcess::connect(socket());
    ASSERT_TRUE(client_) << "cellbenchd did not come up";
  }

  [[nodiscard]] std::string socket() const { return (tmp_.path() / "d.sock").string(); }

  /// Writes pose data as the pose CSV and stores the same poses for run `run_id`.
  void add_poses(Storage& s, std::int64_t run_id, const std::string& test,
                 const std::vector<Pose>& poses, int cycles, bool use_labels, std::mt19937& rng,
                 const std::string& csv_name) {
    std::normal_distribution<double> noise(0.0, 0.02);
    std::ostringstream csv;
    csv << std::setprecision(17);
    csv << "pose,cycle," << (use_labels ? "direction," : "") << "cmd_x,cmd_y,cmd_z,x,y,z\n";
    std::int64_t t = 1'000'000;
    for (int c = 1; c <= cycles; ++c) {
      for (std::size_t k = 0; k < poses.size(); ++k) {
        AttainedPose p;
        p.run_id = run_id;
        p.test = test;
        p.pose_index = static_cast<int>(k) + 1;
        p.cycle = c;
        p.t_host_us = t += 500'000;
        for (int i = 0; i < 3; ++i) {
          const auto u = static_cast<std::size_t>(i);
          p.commanded[u] = poses[k].cmd[u];
          p.attained[u] = poses[k].cmd[u] + 0.05 * (i + 1) + noise(rng);
        }
        // The single-marker target measures no orientation: these are not data.
        p.commanded[4] = 90.0;
        p.attained[4] = 90.0;
        if (use_labels) {
          p.label = poses[k].name;
          p.direction = poses[k].direction;
        }
        const std::string name = use_labels ? poses[k].name : "P" + std::to_string(k + 1);
        csv << name << "," << c << ",";
        if (use_labels) csv << poses[k].direction << ",";
        csv << p.commanded[0] << "," << p.commanded[1] << "," << p.commanded[2] << ","
            << p.attained[0] << "," << p.attained[1] << "," << p.attained[2] << "\n";
        ASSERT_TRUE(s.enqueue(p));
        ++poses_stored_[run_id];
      }
    }
    pose_csv_[run_id] = tmp_.write(csv_name, csv.str());
  }

  /// `cellbench iso9283 pose --json` of a pose CSV.
  static json pose_characteristics(const std::string& csv) {
    const auto r = run_process({kCli, "iso9283", "pose", "--input", csv, "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  }

  void prefill() {
    StorageOptions o;
    o.db_path = tmp_.path() / "state" / "cellbench.db";
    fs::create_directories(o.db_path.parent_path());
    std::mt19937 rng(9283);
    Storage s(o);

    // Run 1: a pose test (unlabelled poses P1..P5) with samples, calibration and results.
    const auto run1 =
        s.create_run("test.pose", R"({"test":"pose","cycles":10})", std::nullopt, "connecting");
    const std::vector<Pose> cube{{"P1", "", {1200, 0, 1000}},
                                 {"P2", "", {1400, 200, 1200}},
                                 {"P3", "", {1000, 200, 1200}},
                                 {"P4", "", {1000, -200, 800}},
                                 {"P5", "", {1400, -200, 800}}};
    add_poses(s, run1, "pose", cube, 10, false, rng, "run1.csv");
    std::uniform_real_distribution<double> u(-1000.0, 1000.0);
    for (int i = 0; i < 200; ++i) {
      RobotSample r;
      r.run_id = run1;
      r.t_host_us = 2'000'000 + 4000 * i;
      r.ipoc = static_cast<std::uint32_t>(1000 + 4 * i);
      for (auto& v : r.pose_robot) v = u(rng);
      for (auto& v : r.joints_deg) v = u(rng) / 10.0;
      robot_.push_back(r);
      ASSERT_TRUE(s.enqueue(r));
    }
    for (int i = 0; i < 150; ++i) {
      TrackerSample t;
      t.run_id = run1;
      t.t_host_us = 2'000'000 + 16'667 * i;
      t.t_device_us = 5'000'000 + 16'667 * i;
      t.frame = static_cast<std::uint32_t>(i);
      t.port_handle = i % 2 == 0 ? 10 : 11;
      t.visible = i % 7 != 0;
      for (auto& v : t.p_tracker_mm) v = u(rng);
      t.q_tracker_tool = {0.5, 0.5, -0.5, 0.5};
      t.rms_error_mm = 0.01 + i * 1e-4;
      t.status = static_cast<std::uint32_t>(i % 3);
      tracker_.push_back(t);
      ASSERT_TRUE(s.enqueue(t));
    }
    s.flush();
    characteristics_ = pose_characteristics(pose_csv_[run1]);
    calibration_ = json{{"q_tracker_robot", {0.9, 0.1, 0.3, 0.3}},
                        {"t_tracker_robot_mm", {2500.5, -120.25, 300.125}},
                        {"residual_rms_mm", 0.0123}};
    const auto cal = s.save_calibration(std::nullopt, "manual", calibration_.dump());
    s.set_run_calibration(run1, cal);
    s.save_result(run1, "characteristics", characteristics_.dump());
    s.save_result(run1, "summary",
                  json{{"test", "pose"},
                       {"cycles", 10},
                       {"poses", 5},
                       {"velocity_percent", 100},
                       {"time_scale", 1.0},
                       {"wall_s", 42.5},
                       {"calibration_id", cal}}
                      .dump());
    s.save_result(
        run1, "alarms",
        json::array({json{{"name", "drift_alarm"}, {"t_host_us", 1234}, {"value", 0.25}}}).dump());
    s.save_result(run1, "latency", json{{"robot_us", 8000}, {"tracker_us", 12500}}.dump());
    s.record_transition(run1, "connecting", "measuring", "connected", "", false);
    s.record_transition(run1, "measuring", "done", "finished", "", true);

    // Run 2: multidirectional, with pose labels and approach directions.
    const auto run2 = s.create_run("test.multidirectional", "{}", std::nullopt, "connecting");
    std::vector<Pose> multi;
    for (const char* p : {"P1", "P2", "P4"}) {
      for (const char* d : {"+X", "+Y", "+Z"}) {
        const auto base = cube[p[1] == '1' ? 0 : p[1] == '2' ? 1 : 3].cmd;
        multi.push_back({p, d, base});
      }
    }
    add_poses(s, run2, "multidirectional", multi, 10, true, rng, "run2.csv");
    s.record_transition(run2, "connecting", "aborted", "abort", "operator", true);

    // Run 3: nothing stored.
    const auto run3 = s.create_run("calibrate.base", "{}", std::nullopt, "connecting");
    s.record_transition(run3, "connecting", "failed", "error", "tracker not found", true);

    // Run 4: a path test: two cycles along x at y offsets 1 and 3 mm (AT 2, RT 1).
    const auto run4 = s.create_run("test.path", "{}", std::nullopt, "connecting");
    std::ostringstream samples;
    samples << "cycle,t,x,y,z\n";
    for (int c = 1; c <= 2; ++c) {
      for (int k = 0; k <= 1000; ++k) {
        samples << c << "," << 0.001 * k << "," << 0.1 * k << "," << (c == 1 ? 1 : 3) << ",0\n";
      }
    }
    const auto path = run_process(
        {kCli, "iso9283", "path", "--command",
         tmp_.write("linear.json", R"({"type": "linear", "from": [0, 0, 0], "to": [100, 0, 0],
                                       "velocity_mm_s": 100, "analysis": {"planes": 20}})"),
         "--samples", tmp_.write("samples.csv", samples.str()), "--json"});
    ASSERT_EQ(path.exit_code, 0) << path.err;
    s.save_result(run4, "characteristics", path.out);
    s.save_result(
        run4, "validation",
        json{{"poses", 8}, {"max_error_mm", {0.012, 0.021, 0.009}}, {"within", true}}.dump());
    s.save_result(run4, "path_metrics",
                  json::array({json{{"motion", 1}, {"rms_mm", 0.05}}}).dump());
    s.record_transition(run4, "connecting", "done", "finished", "", true);
    s.flush();
  }

  json call(const std::string& method, const json& params) {
    return json::parse(client_->call(method, params.dump()));
  }

  TempDir tmp_{"cb_runs_cli"};
  std::optional<DaemonProcess> daemon_;
  std::optional<ControlClient> client_;
  std::map<std::int64_t, std::string> pose_csv_;
  std::map<std::int64_t, std::int64_t> poses_stored_;
  std::vector<RobotSample> robot_;
  std::vector<TrackerSample> tracker_;
  json characteristics_;
  json calibration_;
};

TEST_F(DaemonRunsCli, ExportWritesFilesTheOfflineToolsRead) {
  const fs::path dir = tmp_.path() / "out" / "run1";
  const auto r = run_process({kCli, "export", "1", dir.string(), "--socket", socket(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json answer = json::parse(r.out);
  EXPECT_EQ(answer["dir"], dir.string());
  std::map<std::string, std::int64_t> rows;
  for (const auto& f : answer["files"]) rows[f["name"]] = f["rows"];
  EXPECT_EQ(rows["attained_poses.csv"], 50);
  EXPECT_EQ(rows["robot_samples.csv"], 200);
  EXPECT_EQ(rows["tracker_samples.csv"], 150);
  EXPECT_EQ(rows["results.json"], 4);
  EXPECT_TRUE(rows.count("calibration.json"));
  EXPECT_TRUE(rows.count("run.json"));
  for (const auto& [name, n] : rows) EXPECT_TRUE(fs::exists(dir / name)) << name;
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_NE(e.path().extension(), ".partial") << "left behind: " << e.path();
  }

  // The pose data gives the very characteristics stored for the run.
  const json again = pose_characteristics((dir / "attained_poses.csv").string());
  ASSERT_EQ(again["poses"].size(), characteristics_["poses"].size());
  for (std::size_t i = 0; i < again["poses"].size(); ++i) {
    const auto& a = again["poses"][i];
    const auto& b = characteristics_["poses"][i];
    EXPECT_EQ(a["pose"], b["pose"]);
    EXPECT_EQ(a["n"], 10);
    EXPECT_FALSE(a.contains("AP_a")) << "a single-marker run exports positions only";
    for (const char* k : {"AP_p", "AP_x", "AP_y", "AP_z", "RP_l"}) {
      EXPECT_NEAR(a[k].get<double>(), b[k].get<double>(), 1e-12) << k;
    }
  }

  // Samples: every value as stored (shortest round-trip text).
  const auto robot = read_csv(dir / "robot_samples.csv");
  ASSERT_EQ(robot.size(), robot_.size() + 1);
  const auto& rh = robot[0];
  for (std::size_t i = 0; i < robot_.size(); ++i) {
    const auto& f = robot[i + 1];
    EXPECT_EQ(std::stoll(f[column(rh, "t_host_us")]), robot_[i].t_host_us);
    EXPECT_EQ(std::stoll(f[column(rh, "ipoc")]), robot_[i].ipoc);
    EXPECT_EQ(std::stod(f[column(rh, "x")]), robot_[i].pose_robot[0]);
    EXPECT_EQ(std::stod(f[column(rh, "c")]), robot_[i].pose_robot[5]);
    EXPECT_EQ(std::stod(f[column(rh, "a6")]), robot_[i].joints_deg[5]);
  }
  const auto tracker = read_csv(dir / "tracker_samples.csv");
  ASSERT_EQ(tracker.size(), tracker_.size() + 1);
  const auto& th = tracker[0];
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const auto& f = tracker[i + 1];
    EXPECT_EQ(std::stoll(f[column(th, "t_device_us")]), tracker_[i].t_device_us);
    EXPECT_EQ(std::stoi(f[column(th, "port_handle")]), tracker_[i].port_handle);
    EXPECT_EQ(f[column(th, "visible")], tracker_[i].visible ? "1" : "0");
    EXPECT_EQ(std::stod(f[column(th, "y")]), tracker_[i].p_tracker_mm[1]);
    EXPECT_EQ(std::stod(f[column(th, "qz")]), tracker_[i].q_tracker_tool[3]);
    EXPECT_EQ(std::stod(f[column(th, "rms_mm")]), tracker_[i].rms_error_mm);
  }

  const json results = json::parse(read_text(dir / "results.json"));
  EXPECT_EQ(results["characteristics"], characteristics_);
  EXPECT_EQ(results["summary"]["wall_s"], 42.5);
  const json cal = json::parse(read_text(dir / "calibration.json"));
  EXPECT_EQ(cal["result"], calibration_);
  EXPECT_EQ(cal["kind"], "manual");
  const json run = json::parse(read_text(dir / "run.json"));
  EXPECT_EQ(run["state"], "done");
  EXPECT_EQ(run["params"]["cycles"], 10);
  ASSERT_FALSE(run["transitions"].empty());
  EXPECT_EQ(run["transitions"].back()["to"], "done");
  EXPECT_EQ(run["transitions"].back()["from"], "measuring");

  // Exporting again replaces the files.
  EXPECT_EQ(run_process({kCli, "export", "1", dir.string(), "--socket", socket()}).exit_code, 0);
  EXPECT_EQ(read_csv(dir / "attained_poses.csv").size(), 51U);
}

TEST_F(DaemonRunsCli, ExportKeepsPoseNamesAndDirectionsForVap) {
  const fs::path dir = tmp_.path() / "run2";
  const auto r = run_process({kCli, "export", "2", dir.string(), "--socket", socket()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("attained_poses.csv"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("90"), std::string::npos) << r.out;  // rows
  EXPECT_FALSE(fs::exists(dir / "calibration.json")) << "run 2 has no calibration";
  const json exported = pose_characteristics((dir / "attained_poses.csv").string());
  const json direct = pose_characteristics(pose_csv_[2]);
  ASSERT_EQ(exported["vAP"].size(), 3U);
  EXPECT_EQ(exported["vAP"], direct["vAP"]);
  EXPECT_EQ(exported["poses"], direct["poses"]);
}

TEST_F(DaemonRunsCli, ExportOfARunWithoutDataWritesEmptyTables) {
  const fs::path dir = tmp_.path() / "run3";
  const auto answer = call("runs.export", json{{"id", 3}, {"dir", dir.string()}});
  ASSERT_TRUE(answer.contains("result")) << answer;
  for (const auto& f : answer["result"]["files"]) {
    if (f["name"].get<std::string>().ends_with(".csv")) {
      EXPECT_EQ(f["rows"], 0) << f;
    }
  }
  EXPECT_EQ(read_csv(dir / "attained_poses.csv").size(), 1U);  // the header
}

TEST_F(DaemonRunsCli, ExportErrorsNameTheProblemAndTheDaemonCarriesOn) {
  auto e = call("runs.export", json{{"id", 99}, {"dir", (tmp_.path() / "x").string()}});
  EXPECT_EQ(e["error"]["code"], -32004) << e;
  EXPECT_EQ(e["error"]["message"], "no run 99");

  e = call("runs.export", json{{"id", 1}, {"dir", "relative/dir"}});
  EXPECT_EQ(e["error"]["code"], -32602) << e;
  EXPECT_NE(e["error"]["message"].get<std::string>().find("absolute"), std::string::npos);

  e = call("runs.export", json{{"id", 1}});
  EXPECT_EQ(e["error"]["code"], -32602) << e;
  e = call("runs.export", json{{"id", 1}, {"dir", "/tmp"}, {"format", "xml"}});
  EXPECT_EQ(e["error"]["code"], -32602) << e;

  // A directory that cannot be created: its parent is a regular file (fails even for root).
  const std::string file = tmp_.write("plain", "x");
  e = call("runs.export", json{{"id", 1}, {"dir", file + "/sub"}});
  EXPECT_EQ(e["error"]["code"], -32020) << e;
  EXPECT_NE(e["error"]["message"].get<std::string>().find(file), std::string::npos) << e;

  if (::geteuid() != 0) {  // permissions do not stop root
    const fs::path ro = tmp_.path() / "readonly";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    e = call("runs.export", json{{"id", 1}, {"dir", ro.string()}});
    EXPECT_EQ(e["error"]["code"], -32020) << e;
    fs::permissions(ro, fs::perms::owner_all);
  }
  EXPECT_TRUE(call("status", json::object()).contains("result"));

  const auto r =
      run_process({kCli, "export", "99", (tmp_.path() / "y").string(), "--socket", socket()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no run 99 (code -32004)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp_.path() / "y"));
}

TEST_F(DaemonRunsCli, ExportTakesARelativeDirFromTheCallersDirectory) {
  // The CLI makes the path absolute before sending it.
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp_.path());
  const auto r = run_process({kCli, "export", "1", "rel/out", "--socket", socket()});
  fs::current_path(cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp_.path() / "rel" / "out" / "attained_poses.csv"));
  EXPECT_NE(r.out.find("exported to " + (tmp_.path() / "rel" / "out").string()), std::string::npos)
      << r.out;
}

TEST_F(DaemonRunsCli, ResultsRendersEveryStoredResult) {
  const auto r = run_process({kCli, "results", "1", "--socket", socket()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string& o = r.out;
  EXPECT_NE(o.find("run #1 test.pose: done"), std::string::npos) << o;
  EXPECT_NE(o.find("calibration used: #1 (manual"), std::string::npos) << o;
  EXPECT_NE(o.find("samples: 200 robot, 150 tracker, 50 attained poses"), std::string::npos) << o;
  EXPECT_NE(o.find("characteristics: ISO 9283 pose (mm; position characteristics only"),
            std::string::npos)
      << o;
  // One table row per pose with its AP_p as `iso9283 pose` computed it.
  for (const auto& p : characteristics_["poses"]) {
    std::ostringstream ap;
    ap << std::fixed << std::setprecision(4) << p["AP_p"].get<double>();
    const auto row = o.find("\n  " + p["pose"].get<std::string>() + " ");
    ASSERT_NE(row, std::string::npos) << o;
    const auto end = o.find('\n', row + 1);
    EXPECT_NE(o.substr(row, end - row).find(ap.str()), std::string::npos)
        << o.substr(row, end - row);
  }
  EXPECT_NE(o.find("distance P2-P4"), std::string::npos) << o;
  EXPECT_NE(o.find("summary:\n"), std::string::npos) << o;
  EXPECT_NE(o.find("  wall_s: 42.5000\n"), std::string::npos) << o;
  EXPECT_NE(o.find("alarms: 1\n  - name drift_alarm, t_host_us 1234, value 0.2500"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("latency:\n"), std::string::npos) << o;  // anything else: indented JSON
  EXPECT_NE(o.find("\"tracker_us\": 12500"), std::string::npos) << o;

  const auto j = run_process({kCli, "results", "1", "--socket", socket(), "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json run = json::parse(j.out);
  EXPECT_EQ(run["results"]["characteristics"], characteristics_);
  EXPECT_EQ(run["calibration"]["result"], calibration_);
}

TEST_F(DaemonRunsCli, ResultsRendersPathCharacteristicsAndValidation) {
  const auto r = run_process({kCli, "results", "4", "--socket", socket()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string& o = r.out;
  EXPECT_NE(o.find("characteristics: ISO 9283 path (linear, 100.0000 mm at 100.0000 mm/s, 2 "
                   "cycles)\n  AT_p 2.0000 mm, RT_p 1.0000 mm over 20 of 20 normal planes\n  "
                   "position characteristics only"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("\n  AV "), std::string::npos) << o;
  EXPECT_NE(o.find("validation:\n  max_error_mm: [0.0120, 0.0210, 0.0090]\n  poses: 8\n  "
                   "within: yes\n"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("path_metrics:\n  -\n    motion: 1\n    rms_mm: 0.0500\n"), std::string::npos)
      << o;
  EXPECT_EQ(o.find("no results stored"), std::string::npos) << o;
}

TEST_F(DaemonRunsCli, ResultsOfRunsWithoutResultsAndUnknownRuns) {
  auto r = run_process({kCli, "results", "3", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("run #3 calibrate.base: failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("note: tracker not found"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no results stored"), std::string::npos) << r.out;
  r = run_process({kCli, "results", "99", "--socket", socket()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("cellbenchd: no run 99"), std::string::npos) << r.err;
  r = run_process({kCli, "results", "1", "--socket", (tmp_.path() / "none.sock").string()});
  EXPECT_EQ(r.exit_code, 69);
  EXPECT_NE(r.err.find("is cellbenchd running?"), std::string::npos) << r.err;
}

TEST_F(DaemonRunsCli, RunsListsThePrefilledRuns) {
  const auto r = run_process({kCli, "runs", "--socket", socket()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("test.multidirectional"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("aborted"), std::string::npos) << r.out;
}

}  // namespace
