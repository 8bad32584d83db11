#include "cellbench/iso9283/command_path.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

TEST(CommandPath, LineGeometryAndPlanes) {
  const CommandPath p = CommandPath::line({0, 0, 0}, {100, 0, 0});
  EXPECT_DOUBLE_EQ(p.length_mm(), 100);
  EXPECT_TRUE(p.point_at(25).isApprox(Eigen::Vector3d(25, 0, 0)));
  // m = 4, margin 0.05: usable 5..95 (90 mm), planes at the centres of 4 parts of 22.5 mm:
  // s = 5 + 11.25, 5 + 33.75, 5 + 56.25, 5 + 78.75.
  const auto planes = p.normal_planes(4, 0.05);
  ASSERT_EQ(planes.size(), 4U);
  EXPECT_NEAR(planes[0].s_mm, 16.25, 1e-12);
  EXPECT_NEAR(planes[3].s_mm, 83.75, 1e-12);
  EXPECT_TRUE(planes[1].normal.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_THROW((void)p.normal_planes(0), Iso9283Error);
  EXPECT_THROW((void)p.normal_planes(10, 0.5), Iso9283Error);
  EXPECT_TRUE(p.corners().empty());
}

TEST(CommandPath, CircleGeometry) {
  const CommandPath c = CommandPath::circle({0, 0, 0}, {0, 0, 1}, {100, 0, 0});
  EXPECT_NEAR(c.length_mm(), 200 * M_PI, 1e-9);
  EXPECT_TRUE(c.point_at(50 * M_PI).isApprox(Eigen::Vector3d(0, 100, 0),
                                             1e-12));  // quarter turn, counter-clockwise
  EXPECT_TRUE(c.tangent_at(0).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  for (const auto& pl : c.normal_planes(36, 0.0)) {
    EXPECT_NEAR(pl.point_mm.norm(), 100, 1e-9);
    EXPECT_NEAR(pl.normal.dot(pl.point_mm), 0.0,
                1e-9);  // the tangent is perpendicular to the radius
  }
  EXPECT_THROW(CommandPath::circle({0, 0, 0}, {0, 0, 1}, {0, 0, 0}), Iso9283Error);
  EXPECT_THROW(CommandPath::circle({0, 0, 0}, {0, 0, 1}, {100, 0, 5}), Iso9283Error);
}

TEST(CommandPath, RectangleStartsMidSideSoAllFourCornersAreInterior) {
  const CommandPath r = CommandPath::rectangle({{0, 0, 0}, {100, 0, 0}, {100, 50, 0}, {0, 50, 0}});
  EXPECT_NEAR(r.length_mm(), 300, 1e-12);
  EXPECT_TRUE(r.start_mm().isApprox(Eigen::Vector3d(0, 25, 0)));
  const auto corners = r.corners();
  ASSERT_EQ(corners.size(), 4U);
  EXPECT_TRUE(corners[0].point_mm.isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(corners[1].u_in.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(corners[1].u_out.isApprox(Eigen::Vector3d::UnitY()));
  // Planes keep away from the corners: margin 0.1 of each segment.
  for (const auto& pl : r.normal_planes(50, 0.1)) {
    for (const auto& c : corners) EXPECT_GT((pl.point_mm - c.point_mm).norm(), 2.5 - 1e-9);
  }
  EXPECT_THROW(CommandPath::rectangle({{0, 0, 0}}), Iso9283Error);
  EXPECT_THROW(CommandPath::line({1, 1, 1}, {1, 1, 1}), Iso9283Error);
}

TEST(CommandPath, ReorientationInterpolatesByArcLength) {
  CommandPath p = CommandPath::line({0, 0, 0}, {100, 0, 0});
  const Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R1;
  R1 << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // Rz(90)
  p.set_orientation(R0, R1);
  // Halfway: Rz(45).
  const Eigen::Matrix3d h = p.orientation_at(50);
  EXPECT_NEAR(h(0, 0), std::cos(M_PI / 4), 1e-12);
  EXPECT_NEAR(h(1, 0), std::sin(M_PI / 4), 1e-12);
  EXPECT_THROW(p.set_velocity_mm_s(0), Iso9283Error);
}

}  // namespace
}  // namespace cellbench::iso9283
