#include "cellbench/iso9283/program_builder.hpp"

#include <gtest/gtest.h>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

const TestCube kCube(Eigen::Vector3d(1000, 0, 800), 500);

TEST(ProgramBuilder, PoseProgramDefaultsToP1P5P4P3P2With30Cycles) {
  const ProgramBuilder b(kCube);
  const TestProgram p = b.pose_accuracy_repeatability();
  EXPECT_EQ(p.cycles, 30U);
  ASSERT_EQ(p.cycle.size(), 5U);
  const char* order[5] = {"P1", "P5", "P4", "P3", "P2"};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(p.cycle[static_cast<std::size_t>(i)].label, order[i]);
    EXPECT_TRUE(p.cycle[static_cast<std::size_t>(i)].measure);
  }
  EXPECT_TRUE(p.cycle[1].target_mm.isApprox(b.poses().pose(5)));
  EXPECT_NE(p.notes.find("P1->P5->P4->P3->P2"), std::string::npos) << p.notes;
  EXPECT_EQ(p.warm_up.cycles, 3U);
}

TEST(ProgramBuilder, OrderVelocityAndLoadAreConfigurable) {
  ProgramOptions o;
  o.pose_order = {1, 2, 3, 4, 5};
  o.velocity_percent = 50;
  o.rated_velocity_mm_s = 2000;
  o.load.percent_of_rated = 10;
  const TestProgram p = ProgramBuilder(kCube, o).pose_accuracy_repeatability();
  EXPECT_EQ(p.cycle[1].label, "P2");
  EXPECT_DOUBLE_EQ(p.cycle[0].velocity.percent_of_rated, 50);
  ASSERT_TRUE(p.cycle[0].velocity.mm_s.has_value());
  EXPECT_DOUBLE_EQ(*p.cycle[0].velocity.mm_s, 1000);
  EXPECT_DOUBLE_EQ(p.load.percent_of_rated, 10);
  o.pose_order = {1, 6};
  EXPECT_THROW(ProgramBuilder(kCube, o), Iso9283Error);
}

TEST(ProgramBuilder, MultidirectionalApproachesFromThreeAxes) {
  const TestProgram p = ProgramBuilder(kCube).multidirectional();
  std::size_t measured = 0;
  for (const auto& m : p.cycle) {
    if (!m.measure) continue;
    ++measured;
    EXPECT_NEAR(m.approach_direction.norm(), 1.0, 1e-12);
    EXPECT_FALSE(m.direction_id.empty());
  }
  EXPECT_EQ(measured, 9U);  // P1, P2, P4 x 3 directions
  // The pre-pose lies 100 mm before the pose along the approach direction.
  EXPECT_TRUE((p.cycle[1].target_mm - p.cycle[0].target_mm).isApprox(Eigen::Vector3d(100, 0, 0)));
}

TEST(ProgramBuilder, MinimumPosingTimeStepsAreCumulative) {
  const ProgramBuilder b(kCube);
  const TestProgram p = b.minimum_posing_time();
  const double expected[7] = {-10, 10, -40, 60, -140, 360, -640};  // cumulative from P1 (Table 19)
  for (int i = 0; i < 7; ++i) {
    const Eigen::Vector3d d = p.cycle[static_cast<std::size_t>(i)].target_mm - b.poses().pose(1);
    EXPECT_TRUE(d.isApprox(Eigen::Vector3d::Constant(expected[i]))) << i << ": " << d.transpose();
  }
  EXPECT_EQ(p.cycles, 3U);
}

TEST(ProgramBuilder, PathProgramsLieInTheTestPlane) {
  const ProgramBuilder b(kCube);
  const Eigen::Vector3d n = b.poses().plane.normal;
  const Eigen::Vector3d c = b.poses().pose(1);
  for (const auto& p : {b.linear_path(), b.circle(true), b.circle(false), b.rectangle(false),
                        b.rectangle(true), b.weaving(), b.reorientation()}) {
    for (const auto& m : p.cycle) EXPECT_NEAR(n.dot(m.target_mm - c), 0.0, 1e-9) << p.name;
  }
  const TestProgram big = b.circle(true);
  EXPECT_NEAR((big.cycle[0].target_mm - c).norm(), 0.4 * 500, 1e-9);  // diameter 80 % of the edge
  EXPECT_NEAR((b.circle(false).cycle[0].target_mm - c).norm(), 0.04 * 500, 1e-9);
  EXPECT_EQ(b.linear_path().cycles, 10U);
  EXPECT_DOUBLE_EQ(b.rectangle(false).cycle[1].blend_mm, 0.0);
  EXPECT_GT(b.rectangle(true).cycle[1].blend_mm, 0.0);
  ASSERT_TRUE(b.weaving().cycle[0].weave.has_value());
  EXPECT_NEAR(b.weaving().cycle[0].weave->direction.dot(n), 0.0, 1e-12);
  EXPECT_GT(b.drift().duration_s, 0.0);
  EXPECT_EQ(b.all().size(), 15U);
  for (const auto& p : b.all()) EXPECT_FALSE(p.cycle.empty()) << p.name;
}

}  // namespace
}  // namespace cellbench::iso9283
