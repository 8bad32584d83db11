#include "cellbench/iso9283/pose_characteristics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

PoseMeasurement at(const std::string& pose, int cycle, const Eigen::Vector3d& cmd,
                   const Eigen::Vector3d& p, const std::string& dir = "") {
  PoseMeasurement m;
  m.pose = pose;
  m.cycle = cycle;
  m.direction = dir;
  m.p_cmd_mm = cmd;
  m.p_mm = p;
  return m;
}

Eigen::Matrix3d rz_deg(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

std::vector<PoseMeasurement> hand_case() {
  // Command (0,0,0); attained (3,1,0), (0,1,0), (1,2,0), (0,0,0).
  const Eigen::Vector3d c(0, 0, 0);
  return {at("P1", 1, c, {3, 1, 0}), at("P1", 2, c, {0, 1, 0}), at("P1", 3, c, {1, 2, 0}),
          at("P1", 4, c, {0, 0, 0})};
}

TEST(PoseStatistics, HandComputedApAndRp) {
  // Barycentre (1, 1, 0): AP_x = 1, AP_y = 1, AP_z = 0, AP_p = sqrt(2).
  // l_j = 2, 1, 1, sqrt(2); l_mean = (4 + sqrt 2) / 4 = 1.3535534;
  // S_l = sqrt(sum (l - l_mean)^2 / 3) = 0.4731359; RP_l = l_mean + 3 S_l = 2.7729612.
  const PoseStatistics s = pose_statistics(hand_case());
  EXPECT_EQ(s.n, 4U);
  EXPECT_TRUE(s.barycentre_mm.isApprox(Eigen::Vector3d(1, 1, 0)));
  EXPECT_NEAR(s.AP_p, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.AP_xyz.x(), 1.0, 1e-12);
  EXPECT_NEAR(s.AP_xyz.y(), 1.0, 1e-12);
  EXPECT_NEAR(s.AP_xyz.z(), 0.0, 1e-12);
  EXPECT_NEAR(s.l_mean_mm, 1.3535533906, 1e-9);
  EXPECT_NEAR(s.S_l_mm, 0.4731359478, 1e-9);
  EXPECT_NEAR(s.RP_l, 2.7729612339, 1e-9);
  EXPECT_FALSE(s.has_orientation);
}

TEST(PoseStatistics, HandComputedOrientationApAndRp) {
  // Command identity; attained rotations about base Z by +1, -1, +3, +1 deg: c = 1, -1, 3, 1.
  // AP_c = mean = 1; S_c = sqrt((0 + 4 + 4 + 0) / 3) = 1.6329932; RP_c = 3 S_c = 4.8989795.
  auto ms = hand_case();
  const double c[4] = {1, -1, 3, 1};
  for (int j = 0; j < 4; ++j) {
    ms[static_cast<std::size_t>(j)].has_orientation = true;
    ms[static_cast<std::size_t>(j)].R = rz_deg(c[j]);
  }
  const PoseStatistics s = pose_statistics(ms);
  ASSERT_TRUE(s.has_orientation);
  EXPECT_NEAR(s.AP_abc_deg.z(), 1.0, 1e-9);
  EXPECT_NEAR(s.AP_abc_deg.x(), 0.0, 1e-9);
  EXPECT_NEAR(s.RP_abc_deg.z(), 4.8989794856, 1e-8);
  EXPECT_NEAR(s.RP_abc_deg.y(), 0.0, 1e-9);
}

TEST(PoseStatistics, PerfectRobotHasZeroAccuracy) {
  std::vector<PoseMeasurement> ms;
  for (int j = 1; j <= 30; ++j) ms.push_back(at("P3", j, {100, -200, 300}, {100, -200, 300}));
  const PoseStatistics s = pose_statistics(ms);
  EXPECT_EQ(s.AP_p, 0.0);
  EXPECT_EQ(s.RP_l, 0.0);
}

TEST(PoseStatistics, RepeatabilityIsTranslationInvariant) {
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 0.02);
  std::vector<PoseMeasurement> a;
  std::vector<PoseMeasurement> b;
  const Eigen::Vector3d shift(1234.5, -678.9, 42.0);
  for (int j = 1; j <= 30; ++j) {
    const Eigen::Vector3d p(500 + g(rng), g(rng), 700 + g(rng));
    a.push_back(at("P1", j, {500, 0, 700}, p));
    b.push_back(at("P1", j, Eigen::Vector3d(500, 0, 700) + shift, p + shift));
  }
  const PoseStatistics sa = pose_statistics(a);
  const PoseStatistics sb = pose_statistics(b);
  EXPECT_NEAR(sa.RP_l, sb.RP_l, 1e-9);
  EXPECT_NEAR(sa.AP_p, sb.AP_p, 1e-9);
  // Moving only the attained points moves AP, never RP.
  for (auto& m : b) m.p_cmd_mm -= shift;
  const PoseStatistics sc = pose_statistics(b);
  EXPECT_NEAR(sc.RP_l, sa.RP_l, 1e-9);
  EXPECT_NEAR(sc.AP_p, (sa.barycentre_mm + shift - sa.p_cmd_mm).norm(), 1e-9);
}

TEST(PoseStatistics, GaussianClusterGivesRpNear3615Sigma) {
  // 3-D isotropic Gaussian: E[l] = sigma sqrt(8/pi), SD(l) = sigma sqrt(3 - 8/pi), so
  // RP -> (1.5958 + 3 * 0.6734) sigma = 3.6161 sigma for large n.
  std::mt19937 rng(2026);
  const double sigma = 0.05;
  std::normal_distribution<double> g(0.0, sigma);
  std::vector<PoseMeasurement> ms;
  for (int j = 1; j <= 20000; ++j) ms.push_back(at("P1", j, {0, 0, 0}, {g(rng), g(rng), g(rng)}));
  const PoseStatistics s = pose_statistics(ms);
  EXPECT_NEAR(s.RP_l / sigma, 3.6161, 0.03);
  EXPECT_LT(s.AP_p, 0.005);
}

TEST(PoseStatistics, RejectsBadInput) {
  EXPECT_THROW((void)pose_statistics({}), Iso9283Error);
  auto ms = hand_case();
  EXPECT_THROW((void)pose_statistics({ms[0]}), Iso9283Error);
  ms[2].p_cmd_mm.x() += 0.01;  // command changes between cycles
  EXPECT_THROW((void)pose_statistics(ms), Iso9283Error);
  ms = hand_case();
  ms[1].p_mm.y() = std::nan("");
  EXPECT_THROW((void)pose_statistics(ms), Iso9283Error);
  ms = hand_case();
  ms.push_back(ms[0]);  // cycle 1 twice
  EXPECT_THROW((void)analyze_poses(ms), Iso9283Error);
}

// The standard pose test visits P1, P5, P4, P3, P2; the report lists the poses by name, with a
// trailing number compared as a number, and each pose's directions in the order they were seen.
TEST(PoseReportOrder, PosesByNameDirectionsAsSeen) {
  const Eigen::Vector3d c(0, 0, 0);
  std::vector<PoseMeasurement> ms;
  for (int cycle = 1; cycle <= 2; ++cycle) {
    for (const char* pose : {"P1", "P5", "P10", "P4", "P3", "P2"}) {
      ms.push_back(at(pose, cycle, c, {0.1 * cycle, 0, 0}, "+x"));
      ms.push_back(at(pose, cycle, c, {0.1 * cycle, 0, 0}, "-x"));
    }
  }
  const PoseReport r = analyze_poses(ms);
  std::vector<std::string> order;
  for (const auto& p : r.poses) order.push_back(p.pose + " " + p.direction);
  EXPECT_EQ(order, (std::vector<std::string>{"P1 +x", "P1 -x", "P2 +x", "P2 -x", "P3 +x", "P3 -x",
                                             "P4 +x", "P4 -x", "P5 +x", "P5 -x", "P10 +x",
                                             "P10 -x"}));
}

TEST(MultiDirectional, LargestDistanceBetweenDirectionBarycentres) {
  // Barycentres (0,0,0), (3,4,0), (0,0,1): pairwise 5, 1, sqrt(26) -> vAP = sqrt(26) = 5.0990195.
  std::vector<PoseMeasurement> ms;
  const Eigen::Vector3d c(0, 0, 0);
  const Eigen::Vector3d bary[3] = {{0, 0, 0}, {3, 4, 0}, {0, 0, 1}};
  const char* dirs[3] = {"+X", "+Y", "+Z"};
  for (int h = 0; h < 3; ++h) {
    ms.push_back(at("P1", 1, c, bary[h] + Eigen::Vector3d(0.1, 0, 0), dirs[h]));
    ms.push_back(at("P1", 2, c, bary[h] - Eigen::Vector3d(0.1, 0, 0), dirs[h]));
  }
  const PoseReport r = analyze_poses(ms);
  ASSERT_EQ(r.poses.size(), 3U);
  ASSERT_EQ(r.multi_directional.size(), 1U);
  EXPECT_NEAR(r.multi_directional[0].vAP_p, std::sqrt(26.0), 1e-12);
  EXPECT_EQ(r.multi_directional[0].directions.size(), 3U);
}

TEST(Distance, HandComputedAdAndRd) {
  // P2 command (0,0,0) attained (0,0,0); P4 command (100,0,0) attained x = 100.1, 99.9, 100.3.
  // D = 100.1, 99.9, 100.3: D_mean = 100.1, AD_p = 0.1; S_D = sqrt((0 + 0.04 + 0.04) / 2) = 0.2,
  // RD_p = 0.6.
  std::vector<PoseMeasurement> ms;
  const double x[3] = {100.1, 99.9, 100.3};
  for (int j = 0; j < 3; ++j) {
    ms.push_back(at("P2", j + 1, {0, 0, 0}, {0, 0, 0}));
    ms.push_back(at("P4", j + 1, {100, 0, 0}, {x[j], 0, 0}));
  }
  const PoseReport r = analyze_poses(ms);
  ASSERT_EQ(r.distances.size(), 1U);
  const DistanceStatistics& d = r.distances[0];
  EXPECT_EQ(d.n, 3U);
  EXPECT_NEAR(d.D_c_mm, 100.0, 1e-12);
  EXPECT_NEAR(d.AD_p, 0.1, 1e-9);
  EXPECT_NEAR(d.RD_p, 0.6, 1e-9);
  EXPECT_NEAR(d.AD_xyz.x(), 0.1, 1e-9);
  EXPECT_NEAR(d.RD_xyz.x(), 0.6, 1e-9);
}

TEST(Distance, PerAxisUsesAbsoluteDifferences) {
  // Command x difference -10 -> D_cx = |xc1 - xc2| = 10. Attained x differences -10.5, -10.1 ->
  // D_x = 10.5, 10.1 -> mean 10.3 -> AD_x = +0.3 (a signed difference would give -0.3).
  std::vector<PoseMeasurement> from = {at("P2", 1, {0, 0, 0}, {0, 0, 0}),
                                       at("P2", 2, {0, 0, 0}, {0, 0, 0})};
  std::vector<PoseMeasurement> to = {at("P4", 1, {-10, 0, 0}, {-10.5, 0, 0}),
                                     at("P4", 2, {-10, 0, 0}, {-10.1, 0, 0})};
  const DistanceStatistics d = distance_statistics(from, to);
  EXPECT_NEAR(d.AD_xyz.x(), 0.3, 1e-9);
  EXPECT_NEAR(d.AD_p, 0.3, 1e-9);
  // Orientation: P2 at identity, P4 commanded Rz(10), attained Rz(10.5), Rz(10.1): AD_c = 0.3.
  for (auto& m : from) m.has_orientation = true;
  to[0].has_orientation = to[1].has_orientation = true;
  to[0].R_cmd = to[1].R_cmd = rz_deg(10);
  to[0].R = rz_deg(10.5);
  to[1].R = rz_deg(10.1);
  const DistanceStatistics o = distance_statistics(from, to);
  ASSERT_TRUE(o.has_orientation);
  EXPECT_NEAR(o.AD_abc_deg.z(), 0.3, 1e-9);
  // RD_c = 3 * SD(10.5, 10.1) = 3 * 0.2828427 = 0.8485281.
  EXPECT_NEAR(o.RD_abc_deg.z(), 0.8485281374, 1e-8);
}

TEST(Drift, ChangeOfApAndRpBetweenFirstAndLastCycles) {
  // First 2 cycles at (1,0,0) and (1,0,0)+/-: AP 1, RP 0; last 2 cycles at x = 1.5: AP 1.5.
  // dAP = 0.5. RP: first group spread +/-0.1 along y -> l = 0.1, 0.1, RP = 0.1; last group
  // identical points -> RP = 0; dRP = 0.1.
  std::vector<PoseMeasurement> ms = {
      at("P1", 1, {0, 0, 0}, {1, 0.1, 0}), at("P1", 2, {0, 0, 0}, {1, -0.1, 0}),
      at("P1", 3, {0, 0, 0}, {1.2, 0, 0}), at("P1", 4, {0, 0, 0}, {1.5, 0, 0}),
      at("P1", 5, {0, 0, 0}, {1.5, 0, 0})};
  PoseOptions o;
  o.drift_cycles = 2;
  const PoseReport r = analyze_poses(ms, o);
  ASSERT_EQ(r.drift.size(), 1U);
  EXPECT_NEAR(r.drift[0].dAP_p, 0.5, 1e-12);
  EXPECT_NEAR(r.drift[0].dRP_l, 0.1, 1e-12);
  o.drift_cycles = 3;  // needs 6 cycles
  EXPECT_THROW((void)analyze_poses(ms, o), Iso9283Error);
}

TEST(Exchangeability, LargestDistanceBetweenRobotBarycentres) {
  // Robot barycentres (0,0,0), (0.3,0,0), (0,0.4,0): max distance 0.5 (between robots 2 and 3).
  std::vector<PoseStatistics> robots(3);
  robots[1].barycentre_mm = {0.3, 0, 0};
  robots[2].barycentre_mm = {0, 0.4, 0};
  for (auto& r : robots) r.pose = "P1";
  const Exchangeability e = exchangeability(robots);
  EXPECT_NEAR(e.E_p, 0.5, 1e-12);
  EXPECT_EQ(e.robots, 3U);
  EXPECT_THROW((void)exchangeability({robots[0]}), Iso9283Error);
}

}  // namespace
}  // namespace cellbench::iso9283
