// Normal-plane association (ISO 9283 8.2) on paths where the exact crossing is known.
#include "cellbench/iso9283/plane_crossing.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cellbench::iso9283 {
namespace {

Trajectory samples(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p) {
  Trajectory tr;
  tr.t_s = t;
  tr.p_mm.resize(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t k = 0; k < p.size(); ++k) tr.p_mm.col(static_cast<Eigen::Index>(k)) = p[k];
  return tr;
}

NormalPlane plane_x(double x) {
  NormalPlane p;
  p.s_mm = x;
  p.point_mm = {x, 0, 0};
  p.normal = Eigen::Vector3d::UnitX();
  return p;
}

TEST(PlaneCrossing, InterpolatesBetweenTheStraddlingSamples) {
  // Plane x = 50. Samples (40, 1, 0) at t = 0 and (60, 3, 0) at t = 1 straddle it: u = 10/20 = 0.5,
  // crossing (50, 2, 0) at t = 0.5, speed |(20, 2, 0)| / 1 s = 20.0998 mm/s.
  const auto c = associate_crossings(samples({0, 1}, {{40, 1, 0}, {60, 3, 0}}), {plane_x(50)});
  ASSERT_TRUE(c[0].found);
  EXPECT_TRUE(c[0].p_mm.isApprox(Eigen::Vector3d(50, 2, 0), 1e-12));
  EXPECT_NEAR(c[0].t_s, 0.5, 1e-12);
  EXPECT_NEAR(c[0].v_mm_s, std::sqrt(404.0), 1e-12);
}

TEST(PlaneCrossing, UnevenSamplingIsNotNearestPointNorTimeAlignment) {
  // Samples at uneven times; plane x = 20 lies between (19, 0.19, 0) and (29, 0.29, 0)... the path
  // is y = x / 100 (a slanted line), so the true crossing is (20, 0.2, 0). The nearest sample (19,
  // ...) would give y = 0.19, and time alignment at t = 0.2 s (the command time at 100 mm/s) would
  // pick yet another point.
  const std::vector<double> t = {0.0, 0.05, 0.19, 0.6, 0.61, 1.0};
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0},     {5, 0.05, 0},  {19, 0.19, 0},
                                          {29, 0.29, 0}, {30, 0.30, 0}, {100, 1.0, 0}};
  const auto c = associate_crossings(samples(t, p), {plane_x(20), plane_x(29.5), plane_x(80)});
  ASSERT_TRUE(c[0].found && c[1].found && c[2].found);
  EXPECT_TRUE(c[0].p_mm.isApprox(Eigen::Vector3d(20, 0.2, 0), 1e-12));
  EXPECT_NEAR(c[0].t_s, 0.19 + 0.1 * 0.41, 1e-12);  // u = 1/10 of (0.19, 0.6)
  EXPECT_TRUE(c[1].p_mm.isApprox(Eigen::Vector3d(29.5, 0.295, 0), 1e-12));
  EXPECT_TRUE(c[2].p_mm.isApprox(Eigen::Vector3d(80, 0.8, 0), 1e-12));
  // Shifting all time stamps changes no crossing point.
  std::vector<double> t2 = t;
  for (auto& x : t2) x += 123.0;
  const auto c2 = associate_crossings(samples(t2, p), {plane_x(20), plane_x(29.5), plane_x(80)});
  EXPECT_TRUE(c2[0].p_mm.isApprox(c[0].p_mm, 1e-12));
}

TEST(PlaneCrossing, SeveralPlanesBetweenTwoSamples) {
  // One long sample step crosses three planes; each crossing is interpolated on the same chord.
  const auto c = associate_crossings(samples({0, 1}, {{0, 0, 0}, {100, 10, 0}}),
                                     {plane_x(10), plane_x(20), plane_x(30)});
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(c[static_cast<std::size_t>(i)].found);
    EXPECT_NEAR(c[static_cast<std::size_t>(i)].p_mm.y(), 1.0 + i, 1e-12);
  }
}

TEST(PlaneCrossing, ACycleThatStopsShortLeavesTheLastPlanesMissing) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k <= 60; ++k) {  // stops at x = 60
    t.push_back(0.01 * k);
    p.emplace_back(k, 0.1, 0);
  }
  const auto c = associate_crossings(samples(t, p), {plane_x(16.5), plane_x(50.5), plane_x(83.5)});
  EXPECT_TRUE(c[0].found);
  EXPECT_TRUE(c[1].found);
  EXPECT_FALSE(c[2].found);
}

TEST(PlaneCrossing, GapBeyondTheCaptureRadiusSkipsOnlyThatPlane) {
  // The MP swerves 30 mm off the path around x = 50 (capture radius 10 mm), then comes back.
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.01 * k);
    p.emplace_back(k, (k > 40 && k < 60) ? 30.0 : 0.0, 0);
  }
  const auto c = associate_crossings(samples(t, p),
                                     {plane_x(25.5), plane_x(45.5), plane_x(50.5), plane_x(75.5)});
  EXPECT_TRUE(c[0].found);
  EXPECT_FALSE(c[1].found);
  EXPECT_FALSE(c[2].found);
  EXPECT_TRUE(c[3].found);
  EXPECT_NEAR(c[3].p_mm.x(), 75.5, 1e-12);
}

TEST(PlaneCrossing, BackwardCrossingsDoNotCountAndForwardOneAfterOvershootDoes) {
  // The MP goes to x = 12, back to 8 (crossing x = 10 backwards), then forward again. The first
  // forward crossing (on the way to 12, y = 1) is the one associated.
  const auto c = associate_crossings(
      samples({0, 1, 2, 3}, {{0, 1, 0}, {12, 1, 0}, {8, -1, 0}, {20, -1, 0}}), {plane_x(10)});
  ASSERT_TRUE(c[0].found);
  EXPECT_NEAR(c[0].p_mm.y(), 1.0, 1e-12);
  EXPECT_EQ(c[0].sample, 0U);
}

TEST(PlaneCrossing, OrientationIsSlerpedAtTheCrossing) {
  Trajectory tr = samples({0, 1}, {{0, 0, 0}, {10, 0, 0}});
  tr.q_wxyz.resize(4, 2);
  tr.q_wxyz.col(0) << 1, 0, 0, 0;
  tr.q_wxyz.col(1) << std::cos(M_PI / 4), 0, 0, std::sin(M_PI / 4);  // Rz(90)
  const auto c = associate_crossings(tr, {plane_x(5)});              // halfway: Rz(45)
  ASSERT_TRUE(c[0].found);
  EXPECT_NEAR(c[0].q_wxyz(0), std::cos(M_PI / 8), 1e-12);
  EXPECT_NEAR(c[0].q_wxyz(3), std::sin(M_PI / 8), 1e-12);
}

TEST(PlaneCrossing, ARecordingThatStartsLateMissesOnlyThePlanesBehindIt) {
  // Planes every 1 mm from x = 0.5 to 99.5 (more than the lookahead within the capture radius);
  // the recording starts at x = 40.2. Planes 0.5 .. 39.5 are missing, 40.5 .. 99.5 are found.
  std::vector<NormalPlane> planes;
  for (int i = 0; i < 100; ++i) planes.push_back(plane_x(i + 0.5));
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k <= 598; ++k) {
    t.push_back(0.001 * k);
    p.emplace_back(40.2 + 0.1 * k, 0.2, 0);
  }
  const auto c = associate_crossings(samples(t, p), planes);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(c[static_cast<std::size_t>(i)].found, i >= 40) << i;
  EXPECT_NEAR(c[40].p_mm.x(), 40.5, 1e-9);
}

TEST(PlaneCrossing, ClosedPathStartsAtTheFirstPlane) {
  // Full circle r = 5 mm with 100 planes and no margin: the start point is equally close to the
  // first and the last plane (both within the 10 mm capture radius); the walk must start at the
  // first.
  const CommandPath circle = CommandPath::circle({0, 0, 0}, {0, 0, 1}, {5, 0, 0});
  const auto planes = circle.normal_planes(100, 0.0);
  Trajectory tr;
  tr.p_mm.resize(3, 3601);
  for (int k = 0; k <= 3600; ++k) {
    const double th = k * M_PI / 1800;
    tr.p_mm.col(k) = Eigen::Vector3d(5 * std::cos(th), 5 * std::sin(th), 0);
    tr.t_s.push_back(k * 0.001);
  }
  const auto c = associate_crossings(tr, planes);
  for (std::size_t i = 0; i < planes.size(); ++i) EXPECT_TRUE(c[i].found) << i;
}

}  // namespace
}  // namespace cellbench::iso9283
