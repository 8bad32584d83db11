// `cellbench report` end to end: cellbenchd on the simulated cell (time-scaled), a short base
// calibration, a 3-cycle pose test and a 2-cycle linear path test, then the report of each run.
// Checked: the files, that the page holds the run's characteristics and the plots with the right
// marks, and (with Debian's chromium installed) that the page renders in headless Chromium with
// its sections and SVG plots. Without chromium the render check is skipped, or fails when CI=true.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cellbench/test/daemon_process.hpp"
#include "cellbench/test/rpc_connection.hpp"
#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::test::DaemonProcess;
using cellbench::test::RpcConnection;
using cellbench::test::run_process;
using cellbench::test::TempDir;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kCli = CELLBENCH_CLI;
const std::string kDaemon = CELLBENCHD;
const std::string kSimJson = std::string(CELLBENCH_CONFIG_DIR) + "/sim.json";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

/// Starts a run with `method` and waits for its end; returns the run id (0 on failure). The
/// machine running the tests may be loaded: a run that pauses on a stale stream is resumed (the
/// operator's part), at most 20 times; what is tested here is the report, not the pause.
std::int64_t run_to_end(RpcConnection& rpc, const std::string& method, const json& params) {
  const json r = rpc.call(method, params);
  EXPECT_TRUE(r.contains("result")) << method << ": " << r.dump();
  if (!r.contains("result")) return 0;
  const std::int64_t id = r["result"]["run_id"];
  for (int resumes = 0;; ++resumes) {
    const auto n = rpc.wait_notification(
        [&](const json& m) {
          const json p = m.value("params", json::object());
          const std::string to = p.value("to", "");
          return m.value("method", "") == "state" && p.value("run_id", std::int64_t{0}) == id &&
                 (to == "done" || to == "aborted" || to == "failed" || to == "paused");
        },
        240s);
    EXPECT_TRUE(n) << method << " run " << id << " did not end within 240 s";
    if (!n) return 0;
    const json p = n->message["params"];
    if (p["to"] == "paused" && resumes < 20) {
      std::cerr << "run " << id << " paused (" << p.value("reason", "") << "): resuming\n";
      // It may resume by itself (a link back); an operator resume of a running run is refused.
      (void)rpc.call("run.resume", {{"id", id}, {"reason", "report test"}});
      continue;
    }
    EXPECT_EQ(p["to"], "done") << n->message.dump();
    return p["to"] == "done" ? id : 0;
  }
}

std::string find_chromium() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin", "/bin"}) {
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path p = fs::path(dir) / name;
      if (fs::exists(p)) return p.string();
    }
  }
  return {};
}

class ReportCli : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) std::cerr << "---- cellbenchd log ----\n" << daemon_.log(12000) << "\n";
  }

  /// `cellbench report RUN --out DIR`; returns DIR.
  fs::path report(std::int64_t run) {
    const fs::path dir = tmp_.path() / ("report" + std::to_string(run));
    const auto r = run_process({kCli, "report", std::to_string(run), "--out", dir.string(),
                                "--socket", daemon_.socket_path()});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("report.html"), std::string::npos) << r.out;
    return dir;
  }

  TempDir tmp_{"reportcli"};
  DaemonProcess daemon_{
      kDaemon, tmp_.path() / "d",
      DaemonProcess::sim_config(kSimJson,
                                {{"daemon", {{"state_dir", "state"}}},
                                 {"plc", nullptr},
                                 {"sim", {{"time_scale", 5.0}, {"plc", {{"enabled", false}}}}}})};
};

TEST_F(ReportCli, PoseAndPathReportsOfTheSimulatedCell) {
  auto rpc = daemon_.start_and_connect();
  rpc->subscribe({"state"});
  const std::int64_t cal = run_to_end(*rpc, "calibrate", {{"kind", "base"}, {"poses", 8}});
  ASSERT_GT(cal, 0);
  const std::int64_t pose = run_to_end(*rpc, "test.start", {{"test", "pose"}, {"cycles", 3}});
  ASSERT_GT(pose, 0);
  const std::int64_t path = run_to_end(*rpc, "test.start", {{"test", "path"}, {"cycles", 2}});
  ASSERT_GT(path, 0);

  // ---------------------------------------------------------------- the pose test's report
  const json pose_run = rpc->result("runs.get", {{"id", pose}});
  const json ch = pose_run["results"]["characteristics"];
  ASSERT_EQ(ch["poses"].size(), 5U) << ch.dump(2);
  const fs::path pd = report(pose);
  for (const char* f :
       {"report.html", "results.json", "characteristics.csv", "data/attained_poses.csv",
        "data/tracker_samples.csv", "data/robot_samples.csv", "data/run.json", "data/results.json",
        "data/calibration.json", "data/config.json"}) {
    EXPECT_TRUE(fs::exists(pd / f)) << f;
  }
  const std::string html = read_text(pd / "report.html");
  const json results = json::parse(read_text(pd / "results.json"));
  EXPECT_EQ(results["run"]["id"], pose);
  // AP_p, AP_x, AP_y, AP_z, RP_l per pose, each with a stated uncertainty,
  std::string names;
  for (const auto& r : results["characteristics"]) {
    names += r["group"].get<std::string>() + "/" + r["name"].get<std::string>() + " ";
  }
  // and AD/RD of P2-P4 (the pose test's distance pair).
  EXPECT_EQ(results["characteristics"].size(), 33U) << names;
  std::map<std::string, json> by;
  for (const auto& r : results["characteristics"]) {
    by[r["group"].get<std::string>() + "/" + r["name"].get<std::string>()] = r;
    EXPECT_TRUE(r["U_k2"].is_number()) << r.dump();
    if (r["U_k2"].is_number()) {
      EXPECT_GT(r["U_k2"].get<double>(), 0.0) << r.dump();
      EXPECT_LT(r["U_k2"].get<double>(), 0.5) << r.dump();
    }
  }
  for (const auto& p : ch["poses"]) {
    const std::string name = p["pose"];
    ASSERT_TRUE(by.count(name + "/AP_p")) << name;
    EXPECT_DOUBLE_EQ(by[name + "/AP_p"]["value"].get<double>(), p["AP_p"].get<double>());
    EXPECT_DOUBLE_EQ(by[name + "/RP_l"]["value"].get<double>(), p["RP_l"].get<double>());
    // The page shows the value to 4 decimals in the row of that pose.
    const std::regex row("data-name=\"AP_p\" data-group=\"" + name +
                         "\"><td>[^<]*</td><td>AP_p</td><td class=\"num\">([0-9.]+)</td>");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(html, m, row)) << name;
    EXPECT_NEAR(std::stod(m[1]), p["AP_p"].get<double>(), 0.5e-4) << name;
  }
  // The uncertainty inputs come from the run: the simulated tracker's noise (sim.json 0.01 mm)
  // and the base calibration's TRE.
  const json& u = results["uncertainty"];
  EXPECT_NEAR(u["frame_noise_mm"].get<double>(), 0.01, 0.004) << u.dump();
  EXPECT_GT(u["frames_per_pose"].get<double>(), 1.0) << u.dump();
  EXPECT_TRUE(u["registration_tre_mm"].is_number()) << u.dump();
  const std::string csv = read_text(pd / "characteristics.csv");
  EXPECT_EQ(count(csv, "\n"), 34) << csv;
  // One RP circle per pose in each of the two views, of radius RP_l (in um).
  const std::regex circle("<circle class=\"rp-sphere\" data-r=\"([0-9.e+-]+)\"");
  std::vector<double> radii;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), circle);
       it != std::sregex_iterator(); ++it) {
    radii.push_back(std::stod((*it)[1]));
  }
  ASSERT_EQ(radii.size(), 10U);
  for (std::size_t k = 0; k < 5; ++k) {
    const double rp_um = ch["poses"][k]["RP_l"].get<double>() * 1000.0;
    EXPECT_NEAR(radii[2 * k], rp_um, 1e-3 * rp_um + 1e-3);
    EXPECT_NEAR(radii[2 * k + 1], rp_um, 1e-3 * rp_um + 1e-3);
  }
  EXPECT_EQ(count(html, "<circle class=\"pt\""), 5 * 3 * 2);
  // The calibration's residuals: one bar per calibration pose.
  const json calib = json::parse(read_text(pd / "data/calibration.json"));
  ASSERT_TRUE(calib["result"]["residuals"].is_array());
  EXPECT_EQ(count(html, "<rect class=\"bar"),
            static_cast<int>(calib["result"]["residuals"].size()));
  EXPECT_EQ(calib["result"]["residuals"].size(), 8U);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);

  // ---------------------------------------------------------------- the path test's report
  const json path_run = rpc->result("runs.get", {{"id", path}});
  const json pch = path_run["results"]["characteristics"];
  ASSERT_TRUE(pch.contains("AT_p")) << pch.dump(2);
  const fs::path qd = report(path);
  const std::string phtml = read_text(qd / "report.html");
  const json presults = json::parse(read_text(qd / "results.json"));
  std::map<std::string, double> pv;
  for (const auto& r : presults["characteristics"]) {
    if (r["value"].is_number()) pv[r["name"].get<std::string>()] = r["value"].get<double>();
  }
  EXPECT_DOUBLE_EQ(pv["AT_p"], pch["AT_p"].get<double>());
  EXPECT_DOUBLE_EQ(pv["RT_p"], pch["RT_p"].get<double>());
  // Two cycles of deviation along the path, each crossing most planes; the deviations are of
  // the size of AT_p (the same samples, the same planes, one cycle instead of the barycentre).
  const json& dev = presults["path_deviation"];
  ASSERT_EQ(dev.size(), 2U) << presults["notes"].dump(2);
  for (const auto& c : dev) {
    EXPECT_GE(c["planes_crossed"].get<int>(), 90) << c.dump();
    EXPECT_GT(c["max_deviation_mm"].get<double>(), 0.0);
    EXPECT_LT(c["max_deviation_mm"].get<double>(), pch["AT_p"].get<double>() + 1.0) << c.dump();
  }
  // No attained poses here: the noise comes from the frames where the target stood still.
  EXPECT_NEAR(presults["uncertainty"]["frame_noise_mm"].get<double>(), 0.01, 0.005)
      << presults["uncertainty"].dump();
  EXPECT_NE(phtml.find("id=\"path-deviation-plot\""), std::string::npos);
  EXPECT_NE(phtml.find("id=\"velocity-profile-plot\""), std::string::npos);
  EXPECT_EQ(phtml.find("rp-sphere"), std::string::npos);

  // ---------------------------------------------------------------- the calibration's report
  // No characteristics: the page still has every section and the residuals of the 8 poses.
  const fs::path cd = report(cal);
  const std::string chtml = read_text(cd / "report.html");
  EXPECT_EQ(count(chtml, "<rect class=\"bar"), 8);
  EXPECT_NE(chtml.find("No characteristics were computed"), std::string::npos);
  EXPECT_EQ(json::parse(read_text(cd / "results.json"))["characteristics"].size(), 0U);

  // ---------------------------------------------------------------- headless Chromium
  const std::string chromium = find_chromium();
  if (chromium.empty()) {
    const char* ci = std::getenv("CI");  // NOLINT(concurrency-mt-unsafe)
    if (ci != nullptr && std::string(ci) == "true") {
      FAIL() << "chromium is not installed (Debian package chromium; scripts/install-deps)";
    }
    GTEST_SKIP() << "chromium is not installed: the render check was skipped "
                    "(apt-get install chromium)";
  }
  for (const auto& [dir, sections] : std::vector<std::pair<fs::path, std::vector<std::string>>>{
           {pd,
            {"summary", "instrument", "calibration", "characteristics", "pose-clusters",
             "calibration-residuals"}},
           {qd, {"summary", "characteristics", "path-deviation", "velocity-profile"}}}) {
    const fs::path profile = tmp_.path() / ("chromium-" + dir.filename().string());
    const auto r = run_process({chromium, "--headless", "--no-sandbox", "--disable-gpu",
                                "--no-first-run", "--user-data-dir=" + profile.string(),
                                "--dump-dom", "file://" + (dir / "report.html").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The DOM Chromium built: every section, every plot as an <svg> element.
    for (const auto& id : sections) {
      EXPECT_NE(r.out.find("id=\"" + id + "\""), std::string::npos) << id << " in " << dir;
    }
    const std::string page = read_text(dir / "report.html");
    EXPECT_EQ(count(r.out, "<svg"), count(page, "<svg")) << dir;
    EXPECT_GE(count(r.out, "<svg"), dir == pd ? 11 : 3) << dir;
    EXPECT_NE(r.out.find("</table>"), std::string::npos);
    const fs::path png = dir / "screenshot.png";
    const auto s = run_process(
        {chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--user-data-dir=" + profile.string(), "--hide-scrollbars", "--window-size=1200,4000",
         "--screenshot=" + png.string(), "file://" + (dir / "report.html").string()});
    EXPECT_EQ(s.exit_code, 0) << s.err;
    EXPECT_TRUE(fs::exists(png) && fs::file_size(png) > 10000) << png;
    if (const char* keep = std::getenv("CELLBENCH_KEEP_REPORT")) {  // NOLINT
      fs::copy(dir, fs::path(keep) / dir.filename(),
               fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    }
  }
}

}  // namespace
