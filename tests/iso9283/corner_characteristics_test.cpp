#include "cellbench/iso9283/corner_characteristics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

// Dense samples (0.1 mm) along the given polyline of attained points.
Trajectory through(int cycle, const std::vector<Eigen::Vector3d>& pts) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((pts[i + 1] - pts[i]).norm() / 0.1)));
    for (int k = 0; k < n; ++k)
      out.push_back(pts[i] + (pts[i + 1] - pts[i]) * (static_cast<double>(k) / n));
  }
  out.push_back(pts.back());
  Trajectory tr;
  tr.cycle = cycle;
  tr.p_mm.resize(3, static_cast<Eigen::Index>(out.size()));
  for (std::size_t k = 0; k < out.size(); ++k) {
    tr.p_mm.col(static_cast<Eigen::Index>(k)) = out[k];
    tr.t_s.push_back(0.001 * static_cast<double>(k));
  }
  return tr;
}

const CommandPath kCorner = CommandPath::polyline({{0, 0, 0}, {100, 0, 0}, {100, 100, 0}});

TEST(Corners, BlendedCornerRoundOff) {
  // The path cuts the corner E = (100, 0) along (90, 0) -> (100, 10). CR = distance from E to the
  // line x - y = 90: |100 - 0 - 90| / sqrt(2) = 7.0710678. It never goes beyond x = 100: CO = 0.
  const CornerReport r =
      analyze_corners(kCorner, {through(1, {{0, 0, 0}, {90, 0, 0}, {100, 10, 0}, {100, 100, 0}})});
  ASSERT_EQ(r.corners.size(), 1U);
  EXPECT_NEAR(r.CR_mm, 10.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(r.CO_mm, 0.0, 1e-12);
  EXPECT_NEAR(r.corners[0].window_mm, 50.0, 1e-12);  // half the shorter adjacent segment
}

TEST(Corners, SharpCornerOvershoot) {
  // Exact stop with overshoot: (99, 0) -> (100.5, 0) -> (100, 1) -> (100, 100). The path passes
  // through E: CR = 0. Beyond the outgoing line x = 100 by at most 0.5 mm: CO = 0.5.
  // Cycle 2 overshoots 0.3 mm: mean over cycles CO = 0.4, max 0.5.
  const std::vector<Trajectory> cycles = {
      through(1, {{0, 0, 0}, {99, 0, 0}, {100.5, 0, 0}, {100, 1, 0}, {100, 100, 0}}),
      through(2, {{0, 0, 0}, {99, 0, 0}, {100.3, 0, 0}, {100, 1, 0}, {100, 100, 0}})};
  const CornerReport r = analyze_corners(kCorner, cycles);
  EXPECT_NEAR(r.CR_mm, 0.0, 1e-9);
  EXPECT_NEAR(r.corners[0].CO_mm[0], 0.5, 1e-9);
  EXPECT_NEAR(r.CO_mm, 0.4, 1e-9);
  CornerOptions o;
  o.combination = CycleCombination::kMax;
  EXPECT_NEAR(analyze_corners(kCorner, cycles, o).CO_mm, 0.5, 1e-9);
}

TEST(Corners, RectangleHasFourCornersAndMissingCyclesAreCounted) {
  const std::vector<Eigen::Vector3d> e = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}};
  const CommandPath rect = CommandPath::rectangle(e);
  const Trajectory full =
      through(1, {{0, 50, 0}, {0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}, {0, 50, 0}});
  const Trajectory part = through(2, {{0, 50, 0}, {0, 0, 0}, {100, 0, 0}, {100, 30, 0}});  // stops
  const CornerReport r = analyze_corners(rect, {full, part});
  ASSERT_EQ(r.corners.size(), 4U);
  EXPECT_EQ(r.corners[0].cycles.size(), 2U);
  EXPECT_EQ(r.corners[2].missing, 1U);
  EXPECT_NEAR(r.CR_mm, 0.0, 1e-9);
  EXPECT_THROW((void)analyze_corners(CommandPath::line({0, 0, 0}, {1, 0, 0}), {full}),
               Iso9283Error);
  EXPECT_THROW((void)analyze_corners(rect, {through(3, {{0, 500, 0}, {10, 500, 0}})}),
               Iso9283Error);
}

}  // namespace
}  // namespace cellbench::iso9283
