#include "cellbench/daemon/latency_estimator.hpp"

#include <gtest/gtest.h>

#include "synthetic_streams.hpp"

namespace cellbench::daemon {
namespace {

test::Polyline zigzag() {
  const Eigen::Vector3d o = test::kCubeCentre;
  return {{o, o + Eigen::Vector3d(200, 0, 0), o + Eigen::Vector3d(200, 150, 50),
           o + Eigen::Vector3d(0, 150, -50)},
          0.8};
}

TEST(LatencyEstimator, RecoversAKnownShiftBetweenTheStreams) {
  const CellCalibration c = test::truth();
  for (double latency : {0.0125, 0.040, -0.008}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const test::Streams s = test::make_streams(
          zigzag(), c, {.seed = seed, .latency_s = latency, .tracker_noise_mm = 0.01});
      const auto e = estimate_latency(c, s.robot, s.tracker);
      ASSERT_TRUE(e.has_value()) << "latency " << latency << " seed " << seed;
      // 60 Hz tracker, 250 Hz robot: sub-millisecond from the parabolic peak refinement.
      EXPECT_NEAR(e->latency_s, latency, 0.001) << "seed " << seed;
      EXPECT_GT(e->peak, 0.95);
      EXPECT_EQ(e->samples, static_cast<int>(s.tracker.size()));
      EXPECT_GT(e->overlap_s, 2.0);
    }
  }
}

TEST(LatencyEstimator, IndependentOfTheCalibrationAndSkipsInvisibleFrames) {
  // Speed profiles do not depend on the registration: a wrong one gives the same latency.
  const CellCalibration truth = test::truth();
  CellCalibration wrong = truth;
  wrong.t_tracker_robot_mm = {0.0, 0.0, 0.0};
  wrong.q_tracker_robot = {1.0, 0.0, 0.0, 0.0};
  const test::Streams s =
      test::make_streams(zigzag(), truth, {.seed = 9, .latency_s = 0.02, .invisible_every = 7});
  const auto a = estimate_latency(truth, s.robot, s.tracker);
  const auto b = estimate_latency(wrong, s.robot, s.tracker);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->latency_s, b->latency_s);
  EXPECT_NEAR(a->latency_s, 0.02, 0.001);
  EXPECT_LT(a->samples, static_cast<int>(s.tracker.size()));
}

TEST(LatencyEstimator, NothingToTellFromARestingRobotOrTooLittleData) {
  const CellCalibration c = test::truth();
  const test::Polyline rest{{test::kCubeCentre, test::kCubeCentre}, 2.0};
  const test::Streams s = test::make_streams(rest, c, {.seed = 2, .tracker_noise_mm = 0.01});
  EXPECT_FALSE(estimate_latency(c, s.robot, s.tracker).has_value());
  EXPECT_FALSE(estimate_latency(c, {}, s.tracker).has_value());
  const test::Streams moving = test::make_streams(zigzag(), c, {.seed = 3, .latency_s = 0.15});
  // The true latency outside a +-0.05 s window: the peak lands on the edge -> nothing.
  EXPECT_FALSE(estimate_latency(c, moving.robot, moving.tracker, 0.05).has_value());
}

}  // namespace
}  // namespace cellbench::daemon
