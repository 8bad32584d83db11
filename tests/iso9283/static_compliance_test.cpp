#include "cellbench/iso9283/static_compliance.hpp"

#include <gtest/gtest.h>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

TEST(StaticCompliance, HandComputedSlopes) {
  // Cycle 1, unloaded at the origin. +X loads 10 N and 20 N give (0.01, 0.001, 0) and
  // (0.02, 0.002, 0): slope = sum F d / sum F^2 = (10*0.01 + 20*0.02) / (100 + 400) = 0.001 mm/N
  // along x, 0.0001 mm/N along y. A -Z load of 50 N gives (0, 0, -0.1): 0.002 mm/N along -Z.
  // Cycle 2 is offset by (5, 5, 5) mm and behaves the same: displacement is from its own
  // unloaded position.
  std::vector<LoadStep> steps;
  for (int c = 1; c <= 2; ++c) {
    const Eigen::Vector3d o = c == 1 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(5, 5, 5);
    steps.push_back({c, {0, 0, 0}, o});
    steps.push_back({c, {10, 0, 0}, o + Eigen::Vector3d(0.01, 0.001, 0)});
    steps.push_back({c, {20, 0, 0}, o + Eigen::Vector3d(0.02, 0.002, 0)});
    steps.push_back({c, {0, 0, -50}, o + Eigen::Vector3d(0, 0, -0.1)});
  }
  const ComplianceReport r = static_compliance(steps);
  ASSERT_EQ(r.directions.size(), 2U);
  EXPECT_EQ(r.directions[0].direction, "+X");
  EXPECT_EQ(r.directions[0].steps, 4U);
  EXPECT_NEAR(r.directions[0].compliance_along_mm_per_N, 0.001, 1e-12);
  EXPECT_NEAR(r.directions[0].compliance_mm_per_N.y(), 0.0001, 1e-12);
  EXPECT_NEAR(r.directions[0].max_force_N, 20, 1e-12);
  EXPECT_EQ(r.directions[1].direction, "-Z");
  EXPECT_NEAR(r.directions[1].compliance_along_mm_per_N, 0.002, 1e-12);
  EXPECT_NEAR(r.directions[1].max_displacement_mm, 0.1, 1e-12);
}

TEST(StaticCompliance, RejectsOffAxisLoadsAndMissingReference) {
  EXPECT_THROW((void)static_compliance({{1, {0, 0, 0}, {0, 0, 0}}, {1, {10, 5, 0}, {0, 0, 0}}}),
               Iso9283Error);
  EXPECT_THROW((void)static_compliance({{1, {10, 0, 0}, {0, 0, 0}}}), Iso9283Error);
  EXPECT_THROW((void)static_compliance({{1, {0, 0, 0}, {0, 0, 0}}}), Iso9283Error);
}

}  // namespace
}  // namespace cellbench::iso9283
