#include <gtest/gtest.h>

#include <Eigen/Geometry>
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

// forward() multiplies out the modified-DH factors by hand; this checks it against composing
// Rx(alpha) Tx(a) Rz(theta) Tz(d) with Eigen's transforms, on a perturbed arm and seeded random
// axes. Three tool points on the flange's axes pin down the flange orientation as well.
TEST(Kr16Kinematics, ForwardMatchesTheComposedDhFactors) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Kr16Parameters params = Kr16Parameters::nominal();
  for (auto& j : params.joints) {
    j.alpha_deg += 0.5 * u(rng);
    j.a_mm += 2.0 * u(rng);
    j.d_mm += 2.0 * u(rng);
    j.theta_offset_deg += 0.5 * u(rng);
  }
  constexpr double kDeg = M_PI / 180.0;
  const std::array<Eigen::Vector3d, 3> tool_points = {
      Eigen::Vector3d(100, 0, 0), Eigen::Vector3d(0, 100, 0), Eigen::Vector3d(0, 0, 100)};
  for (int i = 0; i < 50; ++i) {
    kuka::JointsDeg q{};
    for (auto& v : q) v = 120.0 * u(rng);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (std::size_t k = 0; k < 6; ++k) {
      const auto& j = params.joints[k];
      T.rotate(Eigen::AngleAxisd(j.alpha_deg * kDeg, Eigen::Vector3d::UnitX()));
      T.translate(Eigen::Vector3d(j.a_mm, 0, 0));
      T.rotate(Eigen::AngleAxisd((j.sign * q[k] + j.theta_offset_deg) * kDeg,
                                 Eigen::Vector3d::UnitZ()));
      T.translate(Eigen::Vector3d(0, 0, j.d_mm));
    }
    for (const Eigen::Vector3d& p_flange : tool_points) {
      Kr16Parameters with_tool = params;
      with_tool.flange_tcp = {p_flange.x(), p_flange.y(), p_flange.z(), 0.0, 0.0, 0.0};
      const auto p = Kr16Kinematics(with_tool).forward(q);
      const Eigen::Vector3d expected = T * p_flange;
      EXPECT_NEAR(p.x_mm, expected.x(), 1e-9) << i;
      EXPECT_NEAR(p.y_mm, expected.y(), 1e-9) << i;
      EXPECT_NEAR(p.z_mm, expected.z(), 1e-9) << i;
    }
  }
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
