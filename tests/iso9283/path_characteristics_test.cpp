#include "cellbench/iso9283/path_characteristics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

// Samples x = 0, dx, 2 dx ... up to x_end along a line, with y = f(x) and t from a time law.
Trajectory line_cycle(int cycle, double x_end, double dx, const std::function<double(double)>& y,
                      const std::function<double(double)>& t_of_x) {
  Trajectory tr;
  tr.cycle = cycle;
  const auto n = static_cast<Eigen::Index>(std::floor(x_end / dx + 1e-9)) + 1;
  tr.p_mm.resize(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double x = static_cast<double>(k) * dx;
    tr.p_mm.col(k) = Eigen::Vector3d(x, y(x), 0);
    tr.t_s.push_back(t_of_x(x));
  }
  return tr;
}

TEST(PathCharacteristics, HandComputedAtAndRt) {
  // Line (0,0,0) -> (100,0,0). Cycle 1 runs at y = +1, cycle 2 at y = +3 (constant offsets), so at
  // every plane the crossings are (x, 1, 0) and (x, 3, 0): barycentre (x, 2, 0), AT = 2;
  // l = 1, 1 -> RT = 1 + 3 * 0 = 1.
  const CommandPath cmd = CommandPath::line({0, 0, 0}, {100, 0, 0});
  const auto t = [](double x) { return x / 100.0; };
  const std::vector<Trajectory> cycles = {line_cycle(
                                              1, 100, 0.7, [](double) { return 1.0; }, t),
                                          line_cycle(
                                              2, 100, 0.7, [](double) { return 3.0; }, t)};
  PathOptions o;
  o.planes = 10;
  const PathReport r = analyze_path(cmd, cycles, o);
  EXPECT_EQ(r.planes_used, 10U);
  EXPECT_NEAR(r.AT_p, 2.0, 1e-12);
  EXPECT_NEAR(r.RT_p, 1.0, 1e-12);
  for (const auto& pl : r.planes) {
    EXPECT_EQ(pl.n, 2U);
    EXPECT_TRUE(pl.barycentre_mm.isApprox(Eigen::Vector3d(pl.plane.point_mm.x(), 2, 0), 1e-12));
  }
}

TEST(PathCharacteristics, AtIsTheMaximumOverPlanesAndRtUsesNMinus1) {
  // Cycle 1 at y = x / 100, cycle 2 at y = x / 100 + 0.2: barycentre y = x / 100 + 0.1, so
  // AT_i = x_i / 100 + 0.1, largest at the last plane (x = 83.75): AT = 0.9375.
  // l = 0.1, 0.1 at every plane -> RT = 0.1 + 3 * 0 = 0.1.
  const CommandPath cmd = CommandPath::line({0, 0, 0}, {100, 0, 0});
  const auto t = [](double x) { return x / 100.0; };
  const std::vector<Trajectory> cycles = {
      line_cycle(
          1, 100, 0.3, [](double x) { return x / 100; }, t),
      line_cycle(
          2, 100, 0.3, [](double x) { return x / 100 + 0.2; }, t)};
  PathOptions o;
  o.planes = 4;  // margin 0.05: planes at 16.25, 38.75, 61.25, 83.75
  const PathReport r = analyze_path(cmd, cycles, o);
  EXPECT_NEAR(r.AT_p, 0.8375 + 0.1, 1e-9);
  EXPECT_NEAR(r.RT_p, 0.1, 1e-9);
}

TEST(PathCharacteristics, HandComputedPathVelocity) {
  // Line 0 -> 1000 mm, commanded 100 mm/s, 90 planes (margin 0.05: planes at 55, 65, ..., 945);
  // velocity window: planes 20 % .. 80 % of the segment -> 205, 215, ..., 795 (60 planes).
  // Cycle 1 runs at 98 mm/s throughout: mean 98, spread 0.
  // Cycle 2 runs at 100 mm/s up to x = 500, then at 104 mm/s: 30 planes at 100, 30 at 104 ->
  // mean 102, spread 4. (Samples every 0.7 mm; no sample pair straddling a window plane
  // contains x = 500.)
  // v_mean = (98 + 102) / 2 = 100 -> AV = 0 %; S_v = sqrt((4 + 4) / 1) = 2.8284271 ->
  // RV = 3 * 2.8284271 / 100 * 100 = 8.4852814 %; FV = max(0, 4) = 4 mm/s.
  CommandPath cmd = CommandPath::line({0, 0, 0}, {1000, 0, 0});
  cmd.set_velocity_mm_s(100);
  const auto zero = [](double) { return 0.0; };
  const std::vector<Trajectory> cycles = {
      line_cycle(1, 1000, 0.7, zero, [](double x) { return x / 98.0; }),
      line_cycle(2, 1000, 0.7, zero,
                 [](double x) { return x <= 500 ? x / 100.0 : 5.0 + (x - 500) / 104.0; })};
  PathOptions o;
  o.planes = 90;
  const PathReport r = analyze_path(cmd, cycles, o);
  ASSERT_TRUE(r.has_velocity);
  EXPECT_EQ(r.velocity_planes, 60U);
  EXPECT_NEAR(r.cycles[0].v_mean_mm_s, 98.0, 1e-9);
  EXPECT_NEAR(r.cycles[1].v_mean_mm_s, 102.0, 1e-9);
  EXPECT_NEAR(r.AV_pct, 0.0, 1e-9);
  EXPECT_NEAR(r.RV_pct, 8.4852813742, 1e-8);
  EXPECT_NEAR(r.FV_mm_s, 4.0, 1e-9);
  EXPECT_NEAR(r.AT_p, 0.0, 1e-9);
}

TEST(PathCharacteristics, HandComputedOrientationAtAndRt) {
  // Command orientation identity; cycle 1 attained Rz(0.2 deg), cycle 2 Rz(0.4 deg) everywhere:
  // c deviations 0.2, 0.4 -> AT_c = |mean| = 0.3; RT_c = 3 * SD = 3 * 0.1414214 = 0.4242641.
  CommandPath cmd = CommandPath::line({0, 0, 0}, {100, 0, 0});
  cmd.set_orientation(Eigen::Matrix3d::Identity());
  const auto t = [](double x) { return x / 100.0; };
  std::vector<Trajectory> cycles = {line_cycle(
                                        1, 100, 1, [](double) { return 0.0; }, t),
                                    line_cycle(
                                        2, 100, 1, [](double) { return 0.0; }, t)};
  const double deg[2] = {0.2, 0.4};
  for (int j = 0; j < 2; ++j) {
    auto& c = cycles[static_cast<std::size_t>(j)];
    const Eigen::Quaterniond q(Eigen::AngleAxisd(deg[j] * M_PI / 180, Eigen::Vector3d::UnitZ()));
    c.q_wxyz.resize(4, c.p_mm.cols());
    for (Eigen::Index k = 0; k < c.p_mm.cols(); ++k) c.q_wxyz.col(k) << q.w(), q.x(), q.y(), q.z();
  }
  const PathReport r = analyze_path(cmd, cycles);
  ASSERT_TRUE(r.has_orientation);
  EXPECT_NEAR(r.AT_abc_deg.z(), 0.3, 1e-9);
  EXPECT_NEAR(r.RT_abc_deg.z(), 0.4242640687, 1e-8);
  EXPECT_NEAR(r.AT_abc_deg.x(), 0.0, 1e-9);
}

TEST(PathCharacteristics, CircleWithRadialOffset) {
  // Circle r = 100 about the origin in z = 0; the robot runs at radius 100.5 (cycle 1) and 100.3
  // (cycle 2): barycentre radius 100.4 -> AT = 0.4 (up to the chord sagitta, < 1e-4 mm for 0.1 deg
  // steps); RT = 0.1 + 0 = 0.1.
  CommandPath cmd = CommandPath::circle({0, 0, 0}, {0, 0, 1}, {100, 0, 0});
  std::vector<Trajectory> cycles;
  for (int j = 0; j < 2; ++j) {
    const double r = j == 0 ? 100.5 : 100.3;
    Trajectory tr;
    tr.cycle = j + 1;
    tr.p_mm.resize(3, 3601);
    for (int k = 0; k <= 3600; ++k) {
      const double th = k * M_PI / 1800;
      tr.p_mm.col(k) = Eigen::Vector3d(r * std::cos(th), r * std::sin(th), 0);
      tr.t_s.push_back(k * 0.001);
    }
    cycles.push_back(tr);
  }
  const PathReport rep = analyze_path(cmd, cycles);
  EXPECT_EQ(rep.planes_used, 100U);
  EXPECT_NEAR(rep.AT_p, 0.4, 1e-4);
  EXPECT_NEAR(rep.RT_p, 0.1, 1e-4);
}

TEST(PathCharacteristics, ACycleThatStopsShortIsReportedNotHidden) {
  // Three cycles on the line 0 -> 100; cycle 3 stops at x = 60. With the default (every cycle
  // must cross a plane) the planes beyond 60 are excluded and listed; cycle 3 reports them missing.
  const CommandPath cmd = CommandPath::line({0, 0, 0}, {100, 0, 0});
  const auto t = [](double x) { return x / 100.0; };
  const auto y = [](double) { return 0.5; };
  const std::vector<Trajectory> cycles = {line_cycle(1, 100, 0.5, y, t),
                                          line_cycle(2, 100, 0.5, y, t),
                                          line_cycle(
                                              3, 60, 0.5, [](double) { return 2.0; }, t)};
  PathOptions o;
  o.planes = 10;  // planes at 9.5, 18.5, ..., 90.5: six below 60
  const PathReport r = analyze_path(cmd, cycles, o);
  EXPECT_EQ(r.planes_used, 6U);  // 9.5 .. 54.5
  EXPECT_EQ(r.cycles[2].missing, 4U);
  EXPECT_EQ(r.cycles[0].missing, 0U);
  EXPECT_FALSE(r.planes.back().used);
  EXPECT_EQ(r.planes.back().n, 2U);
  // Barycentre over the three cycles where all crossed: y = (0.5 + 0.5 + 2) / 3 = 1.
  EXPECT_NEAR(r.AT_p, 1.0, 1e-12);
  // Allowing 2 of 3 cycles brings the last planes back (AT there: y = 0.5).
  o.min_cycles_per_plane = 2;
  EXPECT_EQ(analyze_path(cmd, cycles, o).planes_used, 10U);
}

TEST(PathCharacteristics, RejectsTooFewCyclesAndUnrelatedData) {
  const CommandPath cmd = CommandPath::line({0, 0, 0}, {100, 0, 0});
  const auto t = [](double x) { return x / 100.0; };
  const auto y = [](double) { return 0.0; };
  EXPECT_THROW((void)analyze_path(cmd, {line_cycle(1, 100, 1, y, t)}), Iso9283Error);
  // Data 50 mm away from the path: nothing within the 10 mm capture radius.
  const auto far = [](double) { return 50.0; };
  EXPECT_THROW(
      (void)analyze_path(cmd, {line_cycle(1, 100, 1, far, t), line_cycle(2, 100, 1, far, t)}),
      Iso9283Error);
  Trajectory bad = line_cycle(2, 100, 1, y, t);
  bad.t_s[5] = bad.t_s[4];  // time does not increase
  EXPECT_THROW((void)analyze_path(cmd, {line_cycle(1, 100, 1, y, t), bad}), Iso9283Error);
}

TEST(PathCharacteristics, PerfectRobotHasZeroPathAccuracyOnAnyPath) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> dt(0.0005, 0.002);  // uneven sampling
  CommandPath cmd = CommandPath::rectangle({{0, 0, 0}, {200, 0, 0}, {200, 100, 0}, {0, 100, 0}});
  std::vector<Trajectory> cycles;
  for (int j = 1; j <= 3; ++j) {
    Trajectory tr;
    tr.cycle = j;
    std::vector<Eigen::Vector3d> pts;
    double s = 0.0;
    double time = 0.0;
    while (s <= cmd.length_mm()) {
      pts.push_back(cmd.point_at(s));
      tr.t_s.push_back(time);
      const double step = dt(rng);
      time += step;
      s += 200.0 * step;
    }
    tr.p_mm.resize(3, static_cast<Eigen::Index>(pts.size()));
    for (std::size_t k = 0; k < pts.size(); ++k) tr.p_mm.col(static_cast<Eigen::Index>(k)) = pts[k];
    cycles.push_back(tr);
  }
  const PathReport r = analyze_path(cmd, cycles);
  EXPECT_EQ(r.planes_used, 100U);
  EXPECT_LT(r.AT_p, 1e-9);
  EXPECT_LT(r.RT_p, 1e-9);
}

}  // namespace
}  // namespace cellbench::iso9283
