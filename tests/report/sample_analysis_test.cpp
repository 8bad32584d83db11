#include "cellbench/report/sample_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace cellbench::report {
namespace {

/// A track that goes `cycles` times from A to B at `v` mm/s and back (the return on the same
/// line), resting 0.5 s at each end; cycle k is offset sideways by offset_mm[k]. 100 Hz.
SampleTrack shuttle(const std::array<double, 3>& a, const std::array<double, 3>& b, double v,
                    const std::vector<double>& offset_mm, double noise_mm, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_mm);
  SampleTrack t;
  const double len = std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  const double dt = 0.01;
  double time = 0.0;
  const auto push = [&](double s, double off) {
    std::array<double, 3> p{};
    for (std::size_t k = 0; k < 3; ++k) p[k] = a[k] + (b[k] - a[k]) * s / len + n(rng);
    p[2] += off;  // the line lies in the x-y plane: z is perpendicular to it
    t.t_s.push_back(time);
    t.p_mm.push_back(p);
    time += dt;
  };
  for (const double off : offset_mm) {
    for (int i = 0; i < 50; ++i) push(0.0, 0.0);
    for (double s = 0.0; s < len; s += v * dt) push(s, off);
    for (int i = 0; i < 50; ++i) push(len, 0.0);
    for (double s = len; s > 0.0; s -= v * dt) push(s, 0.0);
  }
  for (int i = 0; i < 50; ++i) push(0.0, 0.0);
  return t;
}

TEST(SampleAnalysis, FindsEachForwardPassAndItsDeviation) {
  std::mt19937 rng(7);
  const std::array<double, 3> a{1000, -200, 800};
  const std::array<double, 3> b{1400, 200, 800};
  const SampleTrack t = shuttle(a, b, 250.0, {0.0, 0.3, 0.1}, 0.0, rng);
  auto passes = find_line_passes(t, a, b);
  ASSERT_EQ(passes.size(), 3U) << "one pass per forward run, the returns are not passes";
  measure_line_deviation(t, a, b, passes, 50);
  EXPECT_NEAR(passes[0].max_deviation_mm, 0.0, 1e-6);
  EXPECT_NEAR(passes[1].max_deviation_mm, 0.3, 1e-6);
  EXPECT_NEAR(passes[2].max_deviation_mm, 0.1, 1e-6);
  for (const auto& p : passes) {
    EXPECT_EQ(p.missing, 0U);
    ASSERT_EQ(p.s_mm.size(), 50U);
    EXPECT_GT(p.s_mm.front(), 0.0);
    for (const double v : p.speed_mm_s) EXPECT_NEAR(v, 250.0, 1e-6);
  }
  EXPECT_EQ(passes[2].cycle, 3);
}

TEST(SampleAnalysis, APassThatLeavesTheLineIsNoPass) {
  std::mt19937 rng(1);
  const std::array<double, 3> a{0, 0, 0};
  const std::array<double, 3> b{500, 0, 0};
  SampleTrack t = shuttle(a, b, 250.0, {0.0, 0.0}, 0.0, rng);
  // Lift the middle of the second forward run 50 mm off the line.
  std::size_t forward = 0;
  for (std::size_t i = 1; i < t.p_mm.size(); ++i) {
    if (t.p_mm[i][0] > t.p_mm[i - 1][0] && t.p_mm[i][0] > 200 && t.p_mm[i][0] < 300) {
      if (t.t_s[i] > 5.0) {
        t.p_mm[i][2] += 50.0;
        ++forward;
      }
    }
  }
  ASSERT_GT(forward, 0U);
  EXPECT_EQ(find_line_passes(t, a, b).size(), 1U);
}

TEST(SampleAnalysis, NoiseEstimateOfAStationaryAndMovingTrack) {
  std::mt19937 rng(3);
  const SampleTrack t =
      shuttle({0, 0, 0}, {600, 0, 0}, 300.0, {0.0, 0.0, 0.0, 0.0, 0.0}, 0.02, rng);
  EXPECT_NEAR(estimate_noise_mm(t), 0.02, 0.002);
  EXPECT_TRUE(std::isnan(estimate_noise_mm(SampleTrack{})));
}

TEST(SampleAnalysis, SpeedProfileOfAConstantVelocity) {
  SampleTrack t;
  for (int i = 0; i < 100; ++i) {
    t.t_s.push_back(0.004 * i);
    t.p_mm.push_back({2.0 * i, 0.0, 0.0});  // 500 mm/s
  }
  std::vector<double> ts;
  const auto v = speed_profile(t, 10, 60, 2, ts);
  ASSERT_EQ(v.size(), 47U);
  ASSERT_EQ(ts.size(), v.size());
  for (const double x : v) EXPECT_NEAR(x, 500.0, 1e-9);
  EXPECT_DOUBLE_EQ(ts.front(), 0.004 * 12);
}

}  // namespace
}  // namespace cellbench::report

namespace cellbench::report {
namespace {

TEST(SampleAnalysis, StationaryRangesAreWhereTheTargetStoodStill) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.01);
  SampleTrack t;
  for (int i = 0; i < 200; ++i) {
    // Still for 60 samples, moving 1 mm per sample for 80, still for 60.
    const double x = i < 60 ? 0.0 : (i < 140 ? (i - 60) * 1.0 : 80.0);
    t.t_s.push_back(0.01 * i);
    t.p_mm.push_back({x + n(rng), n(rng), n(rng)});
  }
  const auto r = stationary_ranges(t, 0.1, 15);
  ASSERT_EQ(r.size(), 8U) << "4 blocks of 15 in each still part";
  for (const auto& [a, b] : r) {
    EXPECT_EQ(b - a, 14U);
    EXPECT_TRUE(b < 60 || a >= 140) << a << ".." << b;
  }
  EXPECT_NEAR(estimate_noise_mm(t, r), 0.01, 0.002);
  EXPECT_GT(estimate_noise_mm(t), 0.0);
}

}  // namespace
}  // namespace cellbench::report
