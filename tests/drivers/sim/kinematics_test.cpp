#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellbench/sim_krc/kr16_kinematics.hpp"
#include "cellbench/sim_krc/trapezoid_profile.hpp"

namespace {

using namespace cellbench;
using sim_krc::Kr16Kinematics;
using sim_krc::Kr16Parameters;

TEST(Kr16Kinematics, HomePoseIsForwardWithFlangeHorizontal) {
  const Kr16Kinematics k(Kr16Parameters::nominal());
  const auto p = k.forward({0, -90, 90, 0, 0, 0});
  // A1 base 675, A2 offset 260, upper arm 680 up, A3 offset 170, forearm 675, flange 200.
  EXPECT_NEAR(p.x_mm, 260.0 + 675.0 + 200.0, 1e-9);
  EXPECT_NEAR(p.y_mm, 0.0, 1e-9);
  EXPECT_NEAR(p.z_mm, 675.0 + 680.0 + 170.0, 1e-9);
  EXPECT_NEAR(std::abs(p.b_deg), 90.0, 1e-6);  // tool z points along base +X
}

TEST(Kr16Kinematics, InverseRoundTripsOnSeededRandomPoses) {
  const Kr16Kinematics k(Kr16Parameters::nominal());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int solved = 0;
  for (int i = 0; i < 100; ++i) {
    const kuka::JointsDeg q = {40 * u(rng), -90 + 30 * u(rng), 90 + 30 * u(rng),
                               60 * u(rng), 50 + 30 * u(rng),  90 * u(rng)};
    const auto target = k.forward(q);
    kuka::JointsDeg seed = q;
    for (auto& v : seed) v += 5.0 * u(rng);  // a nearby seed, as during interpolation
    const auto sol = k.inverse(target, seed);
    ASSERT_TRUE(sol.has_value()) << i;
    const auto back = k.forward(*sol);
    EXPECT_NEAR(back.x_mm, target.x_mm, 1e-5);
    EXPECT_NEAR(back.y_mm, target.y_mm, 1e-5);
    EXPECT_NEAR(back.z_mm, target.z_mm, 1e-5);
    ++solved;
  }
  EXPECT_EQ(solved, 100);
}

TEST(Kr16Kinematics, UnreachableTargetIsRefused) {
  const Kr16Kinematics k(Kr16Parameters::nominal());
  EXPECT_FALSE(k.inverse({5000, 0, 500, 0, 90, 0}, {0, -90, 90, 0, 0, 0}).has_value());
}

TEST(TrapezoidProfile, TrapezoidAndTriangle) {
  const sim_krc::TrapezoidProfile t(100.0, 50.0, 100.0);  // 0.5 s ramps, 1.5 s cruise
  EXPECT_NEAR(t.duration(), 2.5, 1e-12);
  EXPECT_NEAR(t.position(0.5), 12.5, 1e-12);
  EXPECT_NEAR(t.velocity(1.0), 50.0, 1e-12);
  EXPECT_NEAR(t.position(t.duration()), 100.0, 1e-12);
  const sim_krc::TrapezoidProfile tri(1.0, 50.0, 100.0);
  EXPECT_NEAR(tri.peak_velocity(), 10.0, 1e-12);
  EXPECT_NEAR(tri.duration(), 0.2, 1e-12);
  EXPECT_NEAR(tri.position(0.1), 0.5, 1e-12);
  EXPECT_THROW(sim_krc::TrapezoidProfile(1.0, 0.0, 1.0), std::invalid_argument);
}

}  // namespace
