#include "cellbench/daemon/validation_report.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "synthetic_measurements.hpp"
#include "synthetic_streams.hpp"

namespace cellbench::daemon {
namespace {

using test::a3;
using test::v3;

/// Held-out poses where the tracker sees the marker displaced by a known robot-frame offset.
std::vector<StationaryMeasurement> offset_poses(const CellCalibration& c,
                                                const std::vector<Eigen::Vector3d>& offsets) {
  auto ms = test::measurements(c, 99, 0.0, static_cast<int>(offsets.size()), "val");
  for (std::size_t i = 0; i < ms.size(); ++i) {
    ms[i].p_tracker_mm =
        c.p_tracker_from_robot(a3(v3(c.p_robot_marker(ms[i].pose_robot)) + offsets[i]));
  }
  return ms;
}

TEST(ValidationReport, PerAxisStatisticsOfKnownOffsets) {
  const CellCalibration c = test::truth();
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < 8; ++i) d.emplace_back(0.01 * i, -0.02, i % 2 == 0 ? 0.005 : -0.015);
  const nlohmann::json r = validation_report(c, offset_poses(c, d), {}, {}, 0.0, 0.1);
  ASSERT_EQ(r["poses"].size(), 8U);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d mx = Eigen::Vector3d::Zero();
  double max_norm = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    mean += d[i] / 8.0;
    sq += d[i].cwiseProduct(d[i]) / 8.0;
    mx = mx.cwiseMax(d[i].cwiseAbs());
    max_norm = std::max(max_norm, d[i].norm());
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(r["poses"][i]["error_mm"][k].get<double>(), d[i](k), 1e-9);
    EXPECT_EQ(r["poses"][i]["label"], "val" + std::to_string(i + 1));
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r["per_axis"]["mean_mm"][k].get<double>(), mean(k), 1e-9);
    EXPECT_NEAR(r["per_axis"]["max_abs_mm"][k].get<double>(), mx(k), 1e-9);
    EXPECT_NEAR(r["per_axis"]["rms_mm"][k].get<double>(), std::sqrt(sq(k)), 1e-9);
  }
  EXPECT_NEAR(r["max_norm_mm"].get<double>(), max_norm, 1e-9);
  EXPECT_TRUE(r["pass"].get<bool>());  // max 0.07 mm < 0.1
  EXPECT_FALSE(r.contains("path"));
  // The same poses against the seed paper's +-0.03 mm per axis: x (0.07) fails.
  const nlohmann::json strict = validation_report(c, offset_poses(c, d), {}, {}, 0.0, 0.03);
  EXPECT_FALSE(strict["pass"].get<bool>());
  EXPECT_EQ(strict["within_mm"], 0.03);
}

TEST(ValidationReport, NoiseOnlyPassesTheSeedPaperTolerance) {
  // 5 um per axis: with 24 poses the per-axis max stays below 5 sigma = 0.025 < 0.03 mm.
  const CellCalibration c = test::truth();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto ms = test::measurements(c, seed, 0.005, 24, "val");
    const nlohmann::json r = validation_report(c, ms, {}, {}, 0.0, 0.03);
    EXPECT_TRUE(r["pass"].get<bool>()) << r["per_axis"].dump();
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(r["per_axis"]["mean_mm"][k].get<double>()), 5 * 0.005 / std::sqrt(24.0));
      EXPECT_NEAR(r["per_axis"]["rms_mm"][k].get<double>(), 0.005, 0.0025);
    }
  }
}

test::Polyline square_loop() {
  const Eigen::Vector3d o = test::kCubeCentre;
  return {{o, o + Eigen::Vector3d(200, 0, 0), o + Eigen::Vector3d(200, 200, 0),
           o + Eigen::Vector3d(0, 200, 0), o},
          1.0};
}

TEST(ValidationReport, ClosedPathClosesAndMatchesTheRobotWithTheRightLatency) {
  const CellCalibration c = test::truth();
  const double noise = 0.005;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const test::Streams s = test::make_streams(
        square_loop(), c, {.seed = seed, .latency_s = 0.012, .tracker_noise_mm = noise});
    const nlohmann::json r = validation_report(c, {}, s.robot, s.tracker, 0.012, 0.03);
    const nlohmann::json& p = r["path"];
    EXPECT_GT(p["samples"].get<int>(), 250);
    // Closure: the difference of two noisy frames, |N(0, 2 sigma^2 I)| < 5 sqrt(2) sigma.
    EXPECT_LT(p["closure_mm"].get<double>(), 5 * std::sqrt(2.0) * noise);
    EXPECT_LT(p["closure_robot_mm"].get<double>(), 1e-6);
    // Per axis: noise, plus the linear interpolation of the 250 Hz robot stream on the curved
    // speed profile (max a dt^2 / 8 = 987 mm/s^2 * 16e-6 / 8 ~ 2 um).
    for (int k = 0; k < 3; ++k) EXPECT_LT(p["max_abs_mm"][k].get<double>(), 5 * noise + 0.003);
    EXPECT_TRUE(p["pass"].get<bool>());
    EXPECT_TRUE(r["pass"].get<bool>());

    // The same streams without the latency correction: v L = 314 mm/s * 12 ms ~ 3.8 mm errors.
    const nlohmann::json wrong = validation_report(c, {}, s.robot, s.tracker, 0.0, 0.03);
    EXPECT_GT(wrong["path"]["max_norm_mm"].get<double>(), 2.0);
    EXPECT_FALSE(wrong["pass"].get<bool>());
  }
}

TEST(ValidationReport, OpenPathShowsItsClosureError) {
  const CellCalibration c = test::truth();
  test::Polyline open = square_loop();
  open.corners.back() += Eigen::Vector3d(0.0, 0.0, 2.0);
  const test::Streams s = test::make_streams(open, c, {.seed = 4, .tracker_noise_mm = 0.005});
  const nlohmann::json r =
      validation_report(c, test::measurements(c, 4, 0.005), s.robot, s.tracker, 0.0, 0.03);
  EXPECT_NEAR(r["path"]["closure_mm"].get<double>(), 2.0, 0.05);
  EXPECT_NEAR(r["path"]["closure_robot_mm"].get<double>(), 2.0, 1e-6);
  EXPECT_EQ(r["poses"].size(), 24U);
}

TEST(ValidationReport, InvisibleFramesAreSkippedAndAnEmptyPathIsReported) {
  const CellCalibration c = test::truth();
  const test::Streams s = test::make_streams(square_loop(), c, {.seed = 5, .invisible_every = 4});
  const nlohmann::json r = validation_report(c, {}, s.robot, s.tracker, 0.0, 0.03);
  const int visible = static_cast<int>(s.tracker.size() - s.tracker.size() / 4);
  EXPECT_NEAR(r["path"]["samples"].get<int>(), visible, 2);
  EXPECT_EQ(r["path"]["tracker_frames"], s.tracker.size());

  const nlohmann::json none = validation_report(c, {}, s.robot, {}, 0.0, 0.03);
  EXPECT_EQ(none["path"]["samples"], 0);
  EXPECT_FALSE(none["pass"].get<bool>());
  EXPECT_TRUE(none["path"].contains("problem"));
}

TEST(ValidationReport, RejectsNothingToValidateAndBadTolerances) {
  const CellCalibration c = test::truth();
  EXPECT_THROW((void)validation_report(c, {}, {}, {}, 0.0, 0.03), std::invalid_argument);
  const auto ms = test::measurements(c, 1, 0.005, 6);
  EXPECT_THROW((void)validation_report(c, ms, {}, {}, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)validation_report(c, ms, {}, {}, NAN, 0.03), std::invalid_argument);
}

}  // namespace
}  // namespace cellbench::daemon
