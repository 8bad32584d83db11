// A joint (base + tool) calibration run on the simulated cell recovers the simulator's ground
// truth (sim.truth) within the uncertainty the calibration itself predicts. The robot's kinematic
// imperfections are off (the model the calibration fits is then exact), the tracker noise is on,
// so the residuals and uncertainties are those of the noise. Driven only through the socket.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // w x y z

Vec3 vec3(const json& j) { return {j.at(0), j.at(1), j.at(2)}; }
Quat quat(const json& j) { return {j.at(0), j.at(1), j.at(2), j.at(3)}; }
/// `key` in `j` or in one of its object members (the shape of calibration.get is the
/// orchestrator's: the calibration itself or wrapped in an object).
json find_key(const json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  if (j.contains(key)) return j[key];
  for (const auto& [k, v] : j.items()) {
    if (v.is_object() && v.contains(key)) return v[key];
  }
  return nullptr;
}

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/// The angle (rad) of the rotation between two unit quaternions.
double angle_between(const Quat& a, const Quat& b) {
  const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  return 2.0 * std::acos(std::min(1.0, std::abs(dot)));
}

class CalibrationTruth : public ::testing::Test {
 protected:
  void TearDown() override { print_log_on_failure(h_.daemon); }
  Harness h_{sim_config(cell_patch(10.0, false)), "caltruth"};
};

TEST_F(CalibrationTruth, JointCalibrationRecoversTheTruthWithinItsSigma) {
  auto rpc = h_.daemon.start_and_connect();
  rpc->subscribe({"state", "progress"});
  const json truth_r = rpc->call("sim.truth");
  CB_SKIP_IF_MISSING(truth_r, "sim.truth", "the device layer (H1)");
  ASSERT_TRUE(truth_r.contains("result")) << truth_r.dump();
  const json truth = truth_r["result"];

  const json started = rpc->call("calibrate", {{"kind", "joint"}, {"seed", 11}});
  CB_SKIP_IF_MISSING(started, "calibrate", "the run orchestrator (H2)");
  ASSERT_TRUE(started.contains("result")) << started.dump();
  const std::int64_t id = started["result"]["run_id"];
  const json end = wait_run_end_unpaused(*rpc, id, 240s);
  ASSERT_FALSE(end.is_null()) << "the calibration run did not end within 240 s";
  const json run = rpc->result("runs.get", {{"id", id}});
  ASSERT_EQ(end["to"], "done") << end.dump() << "\n" << run.dump(2);

  ASSERT_TRUE(run["results"].contains("calibration")) << run["results"].dump(2);
  const json cal = run["results"]["calibration"];
  EXPECT_EQ(cal.value("kind", ""), "joint") << cal.dump();
  // The run is linked to the calibration it produced, and that one is now current.
  ASSERT_FALSE(run["calibration"].is_null()) << run.dump();
  const json current = rpc->call("calibration.get");
  ASSERT_TRUE(current.contains("result")) << current.dump();

  const Quat q_est = quat(cal.at("q_tracker_robot"));
  const Vec3 t_est = vec3(cal.at("t_tracker_robot_mm"));
  const Vec3 p_est = vec3(cal.at("p_flange_tool_mm"));
  const Vec3 s_rot = vec3(cal.at("std_rotation_rad"));
  const Vec3 s_t = vec3(cal.at("std_translation_mm"));
  const Vec3 s_p = vec3(cal.at("std_p_flange_tool_mm"));
  const Quat q_true = quat(truth.at("T_tracker_robot").at("q"));
  const Vec3 t_true = vec3(truth.at("T_tracker_robot").at("t_mm"));
  const Vec3 p_true = vec3(truth.at("p_flange_marker_mm"));

  // The prediction must be informative, or "within the uncertainty" would say nothing: with
  // tracker noise of 0.01 mm per axis the 1σ values are micrometres, far below these limits.
  EXPECT_GT(norm(s_t), 0.0);
  EXPECT_GT(norm(s_p), 0.0);
  EXPECT_GT(norm(s_rot), 0.0);
  EXPECT_LT(norm(s_t), 0.5) << cal.dump();
  EXPECT_LT(norm(s_p), 0.5) << cal.dump();
  EXPECT_LT(norm(s_rot), 2e-4) << cal.dump();
  // Noise on, imperfections off: the fit residual is the averaged tracker noise.
  EXPECT_GT(cal.value("rms_mm", 0.0), 0.0) << cal.dump();
  EXPECT_LT(cal.value("rms_mm", 1.0), 0.1) << cal.dump();

  // Bounds. Translation and tool offset per axis: 5σ (two-sided Gaussian tail 6e-7 per axis).
  // Rotation: the 3-vector of the rotation error has per-axis σ s_rot in some frame; its length
  // exceeds 5 |s_rot| with a probability below that of one axis exceeding 5σ, whatever the frame.
  // A floor of 1 µm / 1e-8 rad covers rounding of values that are exactly right.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(t_est[i] - t_true[i]), 5.0 * s_t[i] + 1e-3)
        << "t_tracker_robot_mm[" << i << "]: " << t_est[i] << " vs true " << t_true[i] << " (σ "
        << s_t[i] << ")";
    EXPECT_LE(std::abs(p_est[i] - p_true[i]), 5.0 * s_p[i] + 1e-3)
        << "p_flange_tool_mm[" << i << "]: " << p_est[i] << " vs true " << p_true[i] << " (σ "
        << s_p[i] << ")";
  }
  EXPECT_LE(angle_between(q_est, q_true), 5.0 * norm(s_rot) + 1e-8)
      << "rotation error " << angle_between(q_est, q_true) << " rad, predicted σ " << norm(s_rot);
  // The current calibration is the one just produced.
  const json q_current = find_key(current["result"], "q_tracker_robot");
  ASSERT_TRUE(q_current.is_array()) << current.dump();
  // 1e-6 rad: acos near 1 resolves no better than ~1e-8.
  EXPECT_LT(angle_between(quat(q_current), q_est), 1e-6) << current.dump();
}

}  // namespace
}  // namespace cellbench::integration
