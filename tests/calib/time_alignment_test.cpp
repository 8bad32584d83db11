#include "cellbench/calib/time_alignment.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

// A smooth robot TCP path (mm) with a varying speed: a sum of sinusoids per axis.
Eigen::Vector3d path_mm(double t) {
  return {
      1000.0 + 150.0 * std::sin(2.0 * M_PI * 0.31 * t) +
          40.0 * std::sin(2.0 * M_PI * 1.3 * t + 1.0),
      120.0 * std::sin(2.0 * M_PI * 0.47 * t + 0.5) + 30.0 * std::cos(2.0 * M_PI * 0.9 * t),
      900.0 + 80.0 * std::sin(2.0 * M_PI * 0.23 * t + 2.0) + 25.0 * std::sin(2.0 * M_PI * 1.7 * t)};
}

struct Streams {
  std::vector<double> robot_t, tracker_t;
  Eigen::Matrix3Xd robot, tracker;
};

// Robot at robot_hz, tracker at tracker_hz with its own start phase; the tracker sample stamped t
// shows the robot position at t - latency, in the tracker frame, with noise.
Streams make_streams(double latency_s, double robot_hz, double tracker_hz, double duration_s,
                     double robot_noise_mm, double tracker_noise_mm, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(0.2, 0.9, -0.3, 0.4).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(-500, 2000, 1500);
  Streams s;
  const auto nr = static_cast<int>(duration_s * robot_hz);
  const auto nt = static_cast<int>(duration_s * tracker_hz);
  s.robot.resize(3, nr);
  s.tracker.resize(3, nt);
  for (int i = 0; i < nr; ++i) {
    const double t = 0.0013 + i / robot_hz;
    s.robot_t.push_back(t);
    s.robot.col(i) = path_mm(t) + robot_noise_mm * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  for (int i = 0; i < nt; ++i) {
    const double t = 0.0007 + i / tracker_hz;
    s.tracker_t.push_back(t);
    s.tracker.col(i) =
        T * path_mm(t - latency_s) + tracker_noise_mm * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  return s;
}

TEST(TimeAlignment, Recovers12p5msAt250And400Hz) {
  // Robot 250 Hz (KUKA RSI 4 ms), tracker 400 Hz, 12.5 ms latency: within 0.5 ms, for noise of
  // 0.01 mm (robot) and 0.02 mm (tracker) per axis.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Streams s = make_streams(0.0125, 250.0, 400.0, 20.0, 0.01, 0.02, seed);
    const TimeAlignmentResult r = estimate_latency(s.robot_t, s.robot, s.tracker_t, s.tracker);
    EXPECT_NEAR(r.latency_s, 0.0125, 0.0005) << "seed " << seed;
    EXPECT_GT(r.peak_correlation, 0.95);
  }
  // Swapped rates, too.
  const Streams s = make_streams(0.0125, 400.0, 250.0, 20.0, 0.01, 0.02, 7);
  EXPECT_NEAR(estimate_latency(s.robot_t, s.robot, s.tracker_t, s.tracker).latency_s, 0.0125,
              0.0005);
}

TEST(TimeAlignment, NegativeLatencyMeansTheTrackerLeads) {
  const Streams s = make_streams(-0.031, 250.0, 400.0, 15.0, 0.01, 0.02, 4);
  EXPECT_NEAR(estimate_latency(s.robot_t, s.robot, s.tracker_t, s.tracker).latency_s, -0.031,
              0.0005);
}

TEST(TimeAlignment, StandingStillCarriesNoTiming) {
  Streams s = make_streams(0.0125, 250.0, 400.0, 5.0, 0.0, 0.0, 1);
  for (int i = 0; i < s.robot.cols(); ++i) s.robot.col(i) = Eigen::Vector3d(1, 2, 3);
  try {
    (void)estimate_latency(s.robot_t, s.robot, s.tracker_t, s.tracker);
    FAIL();
  } catch (const CalibError& e) {
    EXPECT_EQ(e.kind(), CalibErrorKind::kDegenerate);
  }
}

TEST(TimeAlignment, LatencyOutsideTheWindowIsReported) {
  const Streams s = make_streams(0.35, 250.0, 400.0, 15.0, 0.01, 0.02, 2);
  EXPECT_THROW((void)estimate_latency(s.robot_t, s.robot, s.tracker_t, s.tracker), CalibError);
  TimeAlignmentOptions wide;
  wide.max_lag_s = 0.5;
  EXPECT_NEAR(estimate_latency(s.robot_t, s.robot, s.tracker_t, s.tracker, wide).latency_s, 0.35,
              0.0005);
}

TEST(TimeAlignment, BadStreamsAreRejected) {
  Streams s = make_streams(0.0, 250.0, 400.0, 2.0, 0.0, 0.0, 1);
  std::vector<double> t = s.robot_t;
  t[10] = t[9];
  EXPECT_THROW((void)estimate_latency(t, s.robot, s.tracker_t, s.tracker), CalibError);
  EXPECT_THROW((void)estimate_latency(s.robot_t, s.robot.leftCols(5), s.tracker_t, s.tracker),
               CalibError);
  // 2 s of data cannot hold a +-0.2 s window and the smoothing: too short an overlap? It can;
  // 0.3 s cannot.
  const Streams tiny = make_streams(0.0, 250.0, 400.0, 0.3, 0.0, 0.0, 1);
  EXPECT_THROW((void)estimate_latency(tiny.robot_t, tiny.robot, tiny.tracker_t, tiny.tracker),
               CalibError);
}

}  // namespace
}  // namespace cellbench::calib
