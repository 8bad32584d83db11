// An ISO 9283 pose test on the simulated cell with the robot's kinematic imperfections on: the
// AP and RP the daemon reports agree with AP and RP computed here from the simulator's true
// marker positions (sim.truth {at_host_us} at the attained poses' measurement times) within
// bounds derived below. The calibration is set to the simulator's true one (calibration.set), so
// what is compared is the measurement chain (tracker stream -> stabilisation -> window average ->
// robot frame -> attained pose -> characteristics), not the calibration's own error, which the
// calibration test bounds. Driven only through the socket (plus the files runs.export writes).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
Vec3 vec3(const json& j) { return {j.at(0), j.at(1), j.at(2)}; }

/// A CSV file as rows of named fields ('#' lines are comments).
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> header;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

struct Measurement {
  std::string pose;
  int cycle = 0;
  std::int64_t t_host_us = 0;
  Vec3 cmd{};
  Vec3 attained{};  ///< reported by the daemon (robot base frame)
  Vec3 truth{};     ///< the simulator's true marker position at t_host_us
};

/// ISO 9283 7.2.1 / 7.2.2 for positions: AP = |barycentre - command|, RP = l̄ + 3 S_l.
struct ApRp {
  double ap = 0.0;
  double rp = 0.0;
};
ApRp ap_rp(const std::vector<Vec3>& p, const Vec3& cmd) {
  Vec3 b{};
  for (const auto& x : p)
    for (int i = 0; i < 3; ++i) b[i] += x[i] / static_cast<double>(p.size());
  std::vector<double> l;
  for (const auto& x : p) l.push_back(norm(sub(x, b)));
  double l_mean = 0.0;
  for (double v : l) l_mean += v / static_cast<double>(l.size());
  double ss = 0.0;
  for (double v : l) ss += (v - l_mean) * (v - l_mean);
  const double s_l = std::sqrt(ss / static_cast<double>(l.size() - 1));
  return {norm(sub(b, cmd)), l_mean + 3.0 * s_l};
}

class PoseTruth : public ::testing::Test {
 protected:
  void TearDown() override { print_log_on_failure(h_.daemon); }
  Harness h_{sim_config(cell_patch(10.0, true)), "posetruth"};
};

TEST_F(PoseTruth, ApAndRpAgreeWithTheTruePositions) {
  constexpr int kCycles = 3;
  auto rpc = h_.daemon.start_and_connect();
  rpc->subscribe({"state"});
  const json truth_r = rpc->call("sim.truth");
  CB_SKIP_IF_MISSING(truth_r, "sim.truth", "the device layer (H1)");
  ASSERT_TRUE(truth_r.contains("result")) << truth_r.dump();
  const json set = set_true_calibration(*rpc, truth_r["result"]);
  CB_SKIP_IF_MISSING(set, "calibration.set", "the run orchestrator (H2)");
  ASSERT_TRUE(set.contains("result")) << set.dump();

  const json started = rpc->call("test.start", {{"test", "pose"}, {"cycles", kCycles}});
  ASSERT_TRUE(started.contains("result")) << started.dump();
  const std::int64_t id = started["result"]["run_id"];

  // The simulated KRC keeps its truth for the last 60 simulated seconds only (60 / time_scale host
  // seconds, 6 s here), less than the run lasts; so the truth is sampled at 1 ms steps while the
  // run goes on: after each measurement (a transition out of `measuring`), from where the last
  // sampling ended up to now (at most the last 5 s). Each attained pose's measurement time (the
  // middle of its averaging window, earlier than the transition) is then looked up in these
  // samples. Sampling only the new stretch keeps each sim.truth call short, so the test keeps up
  // with the run also when the daemon is slow (a sanitized build).
  std::map<std::int64_t, Vec3> truth_at;
  std::int64_t sampled_until = now_us() - 5'000'000;
  json end;
  for (;;) {
    const auto n = wait_state(
        *rpc, id,
        [](const json& p) {
          return p.value("from", "") == "measuring" || is_terminal(p.value("to", "")) ||
                 p.value("to", "") == "paused";
        },
        240s);
    ASSERT_TRUE(n) << "the pose test did not end within 240 s";
    // No link is lost in this test: a pause means the run is stuck.
    ASSERT_NE(n->message["params"].value("to", ""), "paused") << n->message.dump();
    if (n->message["params"].value("from", "") == "measuring") {
      const std::int64_t now = now_us();
      json times = json::array();
      for (std::int64_t t = std::max(sampled_until, now - 5'000'000); t <= now; t += 1000) {
        times.push_back(t);
      }
      sampled_until = now;
      const json at = rpc->result("sim.truth", {{"at_host_us", times}})["at"];
      for (const auto& a : at) {
        if (a["p_marker_robot_mm"].is_array()) {
          truth_at[a["t_host_us"].get<std::int64_t>()] = vec3(a["p_marker_robot_mm"]);
        }
      }
    }
    if (is_terminal(n->message["params"].value("to", ""))) {
      end = n->message["params"];
      break;
    }
  }
  const json run = rpc->result("runs.get", {{"id", id}});
  ASSERT_EQ(end["to"], "done") << run.dump(2);
  ASSERT_TRUE(run["results"].contains("characteristics")) << run["results"].dump(2);
  const json poses = run["results"]["characteristics"]["poses"];
  ASSERT_EQ(poses.size(), 5U) << poses.dump(2);

  // The attained poses with their measurement times.
  const std::string dir = (h_.tmp.path() / "export").string();
  const json exported = rpc->call("runs.export", {{"id", id}, {"dir", dir}});
  CB_SKIP_IF_MISSING(exported, "runs.export", "the CLI and export piece (H4)");
  ASSERT_TRUE(exported.contains("result")) << exported.dump();
  std::vector<Measurement> ms;
  for (const auto& row : read_csv(dir + "/attained_poses.csv")) {
    Measurement m;
    m.pose = row.at("pose");
    m.cycle = std::stoi(row.at("cycle"));
    m.t_host_us = std::stoll(row.at("t_host_us"));
    m.cmd = {std::stod(row.at("cmd_x")), std::stod(row.at("cmd_y")), std::stod(row.at("cmd_z"))};
    m.attained = {std::stod(row.at("x")), std::stod(row.at("y")), std::stod(row.at("z"))};
    ms.push_back(m);
  }
  ASSERT_EQ(ms.size(), 5U * kCycles);
  for (auto& m : ms) {
    auto it = truth_at.lower_bound(m.t_host_us);
    if (it == truth_at.end() ||
        (it != truth_at.begin() && m.t_host_us - std::prev(it)->first < it->first - m.t_host_us)) {
      ASSERT_NE(it, truth_at.begin()) << "no truth sampled near " << m.t_host_us;
      --it;
    }
    ASSERT_LE(std::abs(it->first - m.t_host_us), 1000)
        << m.pose << " cycle " << m.cycle << ": no truth sample within 1 ms of its time "
        << m.t_host_us;
    m.truth = it->second;
  }

  // Bounds. Each attained position is the mean of n >= 1 tracker frames taken while the robot
  // stood still (the servo transient of the simulated arm decays with a time constant of ~30 ms
  // of simulated time, long before stabilisation is detected), transformed with the true
  // calibration: its error e = attained - truth is the averaged tracker noise, N(0, σ²/n) per
  // axis, plus at most 0.005 mm per axis of rounding (the NDI TX format has 0.01 mm steps).
  // With n = 1 (the worst case) |e| <= E = 5σ + 0.005·√3 except with probability < 2e-5 per
  // measurement (χ² with 3 d.o.f. beyond 25).
  const double sigma = truth_r["result"].at("tracker_noise_mm").get<double>();
  ASSERT_GT(sigma, 0.0) << "the tracker noise is off";
  const double E = 5.0 * sigma + 0.005 * std::sqrt(3.0);
  for (const auto& m : ms) {
    EXPECT_LE(norm(sub(m.attained, m.truth)), E)
        << m.pose << " cycle " << m.cycle << ": attained vs true marker position";
  }
  // Per pose, with the errors e_j of its N cycles and their mean ē (triangle inequalities):
  //   |AP_measured - AP_true| <= |ē| <= E
  //   |l_j,measured - l_j,true| <= |e_j - ē|, so |l̄ diff| <= max|e_j - ē| and
  //   |S_l diff| <= sqrt(N/(N-1)) max|e_j - ē|, hence
  //   |RP_measured - RP_true| <= (1 + 3 sqrt(N/(N-1))) max_j |e_j - ē| <= (1 + 3 sqrt(N/(N-1))) 2E.
  // The first form of each (from the observed errors) is what is checked; 1e-6 mm for rounding.
  double largest_true_ap = 0.0;
  for (const auto& p : poses) {
    const std::string label = p.at("pose");
    std::vector<Vec3> measured;
    std::vector<Vec3> truth;
    std::vector<Vec3> errors;
    Vec3 cmd{};
    for (const auto& m : ms) {
      if (m.pose != label) continue;
      measured.push_back(m.attained);
      truth.push_back(m.truth);
      errors.push_back(sub(m.attained, m.truth));
      cmd = m.cmd;
    }
    ASSERT_EQ(measured.size(), static_cast<std::size_t>(kCycles)) << label;
    EXPECT_EQ(p.at("n"), kCycles) << label;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.at("command")[i].get<double>(), cmd[i], 1e-6);
    const ApRp t = ap_rp(truth, cmd);
    const ApRp own = ap_rp(measured, cmd);
    largest_true_ap = std::max(largest_true_ap, t.ap);
    Vec3 e_mean{};
    for (const auto& e : errors)
      for (int i = 0; i < 3; ++i) e_mean[i] += e[i] / static_cast<double>(errors.size());
    double spread = 0.0;
    for (const auto& e : errors) spread = std::max(spread, norm(sub(e, e_mean)));
    const double n = static_cast<double>(kCycles);
    const double rp_bound = (1.0 + 3.0 * std::sqrt(n / (n - 1.0))) * spread + 1e-6;
    const double ap = p.at("AP_p");
    const double rp = p.at("RP_l");
    EXPECT_LE(std::abs(ap - t.ap), norm(e_mean) + 1e-6)
        << label << ": AP " << ap << " vs true " << t.ap << " (bound " << norm(e_mean) << ")";
    EXPECT_LE(std::abs(rp - t.rp), rp_bound)
        << label << ": RP " << rp << " vs true " << t.rp << " (bound " << rp_bound << ")";
    // The daemon's characteristics are those of its own attained poses.
    EXPECT_NEAR(ap, own.ap, 1e-6) << label;
    EXPECT_NEAR(rp, own.rp, 1e-6) << label;
  }
  // Imperfections on: the true pose errors are well above the measurement bound, so agreement
  // is not the trivial agreement of two near-zero numbers.
  EXPECT_GT(largest_true_ap, 4.0 * E) << "the simulated robot's AP is too small to test with";
}

}  // namespace
}  // namespace cellbench::integration
