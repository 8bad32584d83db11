#include "cellbench/daemon/online_calibration_monitor.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "synthetic_measurements.hpp"

namespace cellbench::daemon {
namespace {

using test::a3;
using test::v3;

constexpr double kNoise = 0.02;

/// `n` stationary measurements cycling through a 24-pose set, tracker noise kNoise; from update
/// `shift_at` on, the tracker sees everything displaced by `shift_tracker_mm` (the tracker or the
/// robot base was bumped).
std::vector<StationaryMeasurement> run(const CellCalibration& truth, std::uint64_t seed, int n,
                                       int shift_at = -1,
                                       const Eigen::Vector3d& shift_tracker_mm = Eigen::Vector3d::Zero()) {
  const auto poses = test::measurements(truth, seed, 0.0);  // exact; noise added per update
  std::mt19937_64 rng(seed + 12345);
  std::normal_distribution<double> g(0.0, kNoise);
  std::vector<StationaryMeasurement> out;
  for (int i = 0; i < n; ++i) {
    StationaryMeasurement m = poses[static_cast<std::size_t>(i) % poses.size()];
    Eigen::Vector3d p = v3(m.p_tracker_mm) + Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (shift_at >= 0 && i >= shift_at) p += shift_tracker_mm;
    m.p_tracker_mm = a3(p);
    m.cycle = i / static_cast<int>(poses.size()) + 1;
    out.push_back(m);
  }
  return out;
}

TEST(OnlineCalibrationMonitor, NoAlarmOnStationaryNoise) {
  const CellCalibration truth = test::truth();
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    OnlineCalibrationMonitor monitor(truth, {.noise_mm = kNoise});
    double max_chi2 = 0.0;
    for (const StationaryMeasurement& m : run(truth, seed, 240)) {
      const OnlineUpdate u = monitor.update(m);
      ASSERT_FALSE(u.alarm) << "seed " << seed << ": " << u.reason;
      EXPECT_TRUE(u.reason.empty());
      max_chi2 = std::max(max_chi2, u.chi2);
    }
    EXPECT_FALSE(monitor.alarmed());
    EXPECT_GT(max_chi2, 1.0);  // the innovations are real
    // The windowed online fit agrees with the truth at the cube centre within its own TRE.
    const CellCalibration now = monitor.current();
    const double err =
        (test::iso(now) * test::kCubeCentre - test::iso(truth) * test::kCubeCentre).norm();
    EXPECT_LT(err, 5 * now.tre_mm) << "seed " << seed;
    EXPECT_GT(now.tre_mm, 0.0);
    EXPECT_EQ(now.p_flange_tool_mm, truth.p_flange_tool_mm);
  }
}

TEST(OnlineCalibrationMonitor, AlarmsSoonAfterAnInjectedBaseShift) {
  const CellCalibration truth = test::truth();
  const Eigen::Vector3d shift(0.15, -0.1, 0.05);  // 0.19 mm, ~9 sigma of the per-axis noise
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    OnlineCalibrationMonitor monitor(truth, {.window = 30, .noise_mm = kNoise});
    const auto ms = run(truth, seed, 150, 60, shift);
    int alarms = 0;
    int first = -1;
    nlohmann::json last_state;
    for (std::size_t i = 0; i < ms.size(); ++i) {
      const OnlineUpdate u = monitor.update(ms[i]);
      if (u.alarm) {
        ++alarms;
        first = static_cast<int>(i);
        EXPECT_NE(u.reason.find("no longer holds"), std::string::npos) << u.reason;
        EXPECT_NE(u.reason.find(ms[i].label), std::string::npos) << u.reason;
        EXPECT_TRUE(u.state["alarm"].get<bool>());
      }
      last_state = u.state;
    }
    EXPECT_EQ(alarms, 1) << "seed " << seed;  // once per episode
    EXPECT_GE(first, 60) << "seed " << seed;  // not before the shift
    EXPECT_LE(first, 60 + 5) << "seed " << seed;
    EXPECT_TRUE(monitor.alarmed());
    // 90 updates after the shift the 30-pose window sees only shifted poses: the online fit has
    // moved by the shift (at the centroid of its points) within a few noise / sqrt(30).
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(last_state["t_shift_mm"][k].get<double>(), shift(k), 0.02) << "seed " << seed;
    }
    EXPECT_EQ(last_state["poses"], 30);
    EXPECT_EQ(last_state["updates"], 150);
  }
}

TEST(OnlineCalibrationMonitor, ForgettingVariantTracksTheShiftToo) {
  const CellCalibration truth = test::truth();
  const Eigen::Vector3d shift(0.0, 0.0, 0.3);
  OnlineCalibrationMonitor monitor(truth, {.forgetting = 0.9, .noise_mm = kNoise});
  OnlineUpdate u;
  bool alarmed = false;
  for (const auto& m : run(truth, 3, 160, 40, shift)) {
    u = monitor.update(m);
    alarmed = alarmed || u.alarm;
  }
  EXPECT_TRUE(alarmed);
  EXPECT_NEAR(u.state["t_shift_mm"][2].get<double>(), 0.3, 0.03);
  EXPECT_NEAR(monitor.current().t_tracker_robot_mm[2] - truth.t_tracker_robot_mm[2], 0.3, 0.2);
}

TEST(OnlineCalibrationMonitor, ScaleFollowsTheStartCalibrationsFit) {
  // A calibration whose own fit residual was 0.1 mm (3-D rms) must not alarm at that scatter.
  CellCalibration start = test::truth();
  start.rms_mm = std::sqrt(3.0) * 0.06;
  start.tre_mm = 0.02;
  OnlineCalibrationMonitor monitor(start, {.noise_mm = 0.01});
  const auto ms = run(test::truth(), 7, 100);
  const OnlineUpdate u = monitor.update(ms[0]);
  EXPECT_NEAR(u.state["scale_mm"].get<double>(), std::sqrt(0.06 * 0.06 + 0.02 * 0.02 / 3.0), 1e-12);
}

TEST(OnlineCalibrationMonitor, StartsFromTheStoredCalibrationAndRejectsBadInput) {
  const CellCalibration truth = test::truth();
  OnlineCalibrationMonitor monitor(truth, {});
  EXPECT_EQ(monitor.current().t_tracker_robot_mm, truth.t_tracker_robot_mm);
  const auto ms = run(truth, 2, 2);
  (void)monitor.update(ms[0]);
  const OnlineUpdate u = monitor.update(ms[1]);
  EXPECT_FALSE(u.state["online_valid"].get<bool>());  // 2 poses: still the start
  EXPECT_EQ(monitor.current().q_tracker_robot, truth.q_tracker_robot);
  StationaryMeasurement bad = ms[0];
  bad.p_tracker_mm[1] = NAN;
  EXPECT_THROW((void)monitor.update(bad), std::invalid_argument);
  EXPECT_THROW(OnlineCalibrationMonitor(truth, {.forgetting = 1.5}), std::invalid_argument);
  EXPECT_THROW(OnlineCalibrationMonitor(truth, {.window = 2}), std::invalid_argument);
  EXPECT_THROW(OnlineCalibrationMonitor(truth, {.noise_mm = 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace cellbench::daemon
