#include "cellbench/daemon/path_metrics.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "synthetic_streams.hpp"

namespace cellbench::daemon {
namespace {

using test::a3;

constexpr double kNoise = 0.005;

test::Polyline line() {
  return {{test::kCubeCentre + Eigen::Vector3d(-100, -200, 0),
           test::kCubeCentre + Eigen::Vector3d(100, 200, 0)},
          1.5};
}

TEST(PathMetrics, StraightLineWithAKnownLateralOffset) {
  // The true path runs 0.3 mm above the commanded LIN; the robot reports the true path.
  const CellCalibration c = test::truth();
  const test::Polyline path = line();
  const Eigen::Vector3d offset(0.0, 0.0, 0.3);  // perpendicular to the line
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const test::Streams s = test::make_streams(
        path, c,
        {.seed = seed, .latency_s = 0.02, .tracker_noise_mm = kNoise, .true_offset_mm = offset});
    const nlohmann::json r = path_metrics(c, a3(path.corners.front()), a3(path.corners.back()),
                                          s.robot, s.tracker, 0.02);
    EXPECT_EQ(r["samples"], s.tracker.size());
    // vs command: 0.3 mm lateral, plus noise (the distance of a noisy point from the line).
    EXPECT_NEAR(r["vs_command"]["rms_mm"].get<double>(), 0.3, 3 * kNoise);
    EXPECT_NEAR(r["vs_command"]["mean_mm"].get<double>(), 0.3, 3 * kNoise);
    EXPECT_LT(r["vs_command"]["max_mm"].get<double>(), 0.3 + 5 * kNoise);
    EXPECT_GT(r["vs_command"]["max_mm"].get<double>(), 0.3);
    // vs robot: only noise (3-D norm of per-axis noise: rms sqrt(3) sigma, max < 6 sigma).
    EXPECT_NEAR(r["vs_robot"]["rms_mm"].get<double>(), std::sqrt(3.0) * kNoise, kNoise);
    EXPECT_LT(r["vs_robot"]["max_mm"].get<double>(), 6 * kNoise);
    EXPECT_GT(r["vs_robot"]["samples"].get<int>(), 100);
    EXPECT_NEAR(r["length_mm"].get<double>(), std::sqrt(200.0 * 200 + 400 * 400), 1e-9);
    EXPECT_NEAR(r["duration_s"].get<double>(), 1.5 + 1.0, 0.01);
  }
}

TEST(PathMetrics, RobotReportingTheCommandShowsThePathErrorVsRobot) {
  // The robot claims it followed the LIN, the tracker sees 0.2 mm sideways: both metrics see it.
  const CellCalibration c = test::truth();
  const test::Polyline path = line();
  const Eigen::Vector3d lateral = Eigen::Vector3d(2.0, -1.0, 0.0).normalized() * 0.2;
  const test::Streams s = test::make_streams(path, c,
                                             {.seed = 4,
                                              .tracker_noise_mm = kNoise,
                                              .true_offset_mm = lateral,
                                              .robot_reports_truth = false});
  const nlohmann::json r =
      path_metrics(c, a3(path.corners.front()), a3(path.corners.back()), s.robot, s.tracker, 0.0);
  EXPECT_NEAR(r["vs_robot"]["mean_mm"].get<double>(), 0.2, 3 * kNoise);
  EXPECT_NEAR(r["vs_command"]["mean_mm"].get<double>(), 0.2, 3 * kNoise);
}

TEST(PathMetrics, WrongLatencyInflatesTheErrorVsRobotOnly) {
  const CellCalibration c = test::truth();
  const test::Polyline path = line();
  const test::Streams s =
      test::make_streams(path, c, {.seed = 5, .latency_s = 0.015, .tracker_noise_mm = kNoise});
  const nlohmann::json right =
      path_metrics(c, a3(path.corners.front()), a3(path.corners.back()), s.robot, s.tracker, 0.015);
  const nlohmann::json wrong =
      path_metrics(c, a3(path.corners.front()), a3(path.corners.back()), s.robot, s.tracker, 0.0);
  // Peak speed pi/2 * 447 mm / 1.5 s = 468 mm/s: 15 ms of lag is ~7 mm along the path.
  EXPECT_LT(right["vs_robot"]["max_mm"].get<double>(), 6 * kNoise);
  EXPECT_GT(wrong["vs_robot"]["max_mm"].get<double>(), 5.0);
  // Along-path lag does not move points off the commanded line.
  EXPECT_LT(wrong["vs_command"]["max_mm"].get<double>(), 6 * kNoise);
}

TEST(PathMetrics, InvisibleFramesAndEmptyStreams) {
  const CellCalibration c = test::truth();
  const test::Polyline path = line();
  const test::Streams s = test::make_streams(path, c, {.seed = 6, .invisible_every = 3});
  const nlohmann::json r =
      path_metrics(c, a3(path.corners.front()), a3(path.corners.back()), s.robot, s.tracker, 0.0);
  std::size_t visible = 0;
  for (const auto& o : s.tracker) visible += o.visible ? 1 : 0;
  EXPECT_EQ(r["samples"], visible);
  const nlohmann::json none =
      path_metrics(c, a3(path.corners.front()), a3(path.corners.back()), s.robot, {}, 0.0);
  EXPECT_EQ(none["samples"], 0);
  EXPECT_TRUE(none["vs_command"]["max_mm"].is_null());
  EXPECT_TRUE(none["vs_robot"]["rms_mm"].is_null());
  const nlohmann::json no_robot =
      path_metrics(c, a3(path.corners.front()), a3(path.corners.back()), {}, s.tracker, 0.0);
  EXPECT_EQ(no_robot["vs_robot"]["samples"], 0);
  EXPECT_GT(no_robot["vs_command"]["samples"].get<int>(), 0);
}

}  // namespace
}  // namespace cellbench::daemon
