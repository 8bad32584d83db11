#include "cellbench/iso9283/weaving_characteristics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

Trajectory weave_cycle(int cycle, double amplitude, double freq, double noise_mm, unsigned seed) {
  // Along x at 100 mm/s for 10 s (1 kHz), lateral y = amplitude * sin(2 pi f t).
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, noise_mm);
  Trajectory tr;
  tr.cycle = cycle;
  tr.p_mm.resize(3, 10001);
  for (int k = 0; k <= 10000; ++k) {
    const double t = 0.001 * k;
    tr.t_s.push_back(t);
    tr.p_mm.col(k) =
        Eigen::Vector3d(100 * t, amplitude * std::sin(2 * M_PI * freq * t) + g(rng), 0);
  }
  return tr;
}

TEST(Weaving, StrokeAndFrequencyErrors) {
  // Commanded S_c = 5 mm, F_c = 2 Hz; attained 5.5 mm and 2.2 Hz in every cycle:
  // WS = (5.5 - 5) / 5 * 100 = 10 %, WF = (2.2 - 2) / 2 * 100 = 10 %.
  const WeaveCommand cmd{5.0, 2.0, Eigen::Vector3d::UnitY()};
  const std::vector<Trajectory> cycles = {weave_cycle(1, 5.5, 2.2, 0, 1),
                                          weave_cycle(2, 5.5, 2.2, 0, 2),
                                          weave_cycle(3, 5.5, 2.2, 0, 3)};
  const WeavingReport r = analyze_weaving({0, 0, 0}, {1000, 0, 0}, cmd, cycles);
  ASSERT_EQ(r.cycles.size(), 3U);
  EXPECT_GT(r.cycles[0].half_waves, 25U);  // 8 s window x 4.4 half-waves/s
  EXPECT_NEAR(r.S_mean_mm, 5.5, 1e-3);
  EXPECT_NEAR(r.F_mean_hz, 2.2, 1e-3);
  EXPECT_NEAR(r.WS_pct, 10.0, 0.05);
  EXPECT_NEAR(r.WF_pct, 10.0, 0.05);
}

TEST(Weaving, NoiseDoesNotCreateHalfWaves) {
  // 0.05 mm noise near the zero crossings would add crossings without the hysteresis.
  const WeaveCommand cmd{5.0, 2.0, Eigen::Vector3d(0, 1, 0.2)};  // direction is made perpendicular
  const WeavingReport r =
      analyze_weaving({0, 0, 0}, {1000, 0, 0}, cmd, {weave_cycle(1, 5.0, 2.0, 0.05, 9)});
  EXPECT_NEAR(r.WF_pct, 0.0, 0.2);
  EXPECT_NEAR(r.WS_pct, 0.0, 4.0);  // the peak of noisy data is biased up by about 2 sigma / 5 mm
}

TEST(Weaving, NoWeaveIsAnError) {
  const WeaveCommand cmd{5.0, 2.0, Eigen::Vector3d::UnitY()};
  EXPECT_THROW(
      (void)analyze_weaving({0, 0, 0}, {1000, 0, 0}, cmd, {weave_cycle(1, 0.0, 2.0, 0, 1)}),
      Iso9283Error);
  EXPECT_THROW((void)analyze_weaving({0, 0, 0}, {1000, 0, 0},
                                     WeaveCommand{5.0, 2.0, Eigen::Vector3d::UnitX()},
                                     {weave_cycle(1, 5.0, 2.0, 0, 1)}),
               Iso9283Error);
}

}  // namespace
}  // namespace cellbench::iso9283
