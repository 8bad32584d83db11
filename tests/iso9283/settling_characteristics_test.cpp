#include "cellbench/iso9283/settling_characteristics.hpp"

#include <gtest/gtest.h>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

Trajectory along_x(const std::vector<double>& t, const std::vector<double>& x) {
  Trajectory tr;
  tr.t_s = t;
  tr.p_mm.resize(3, static_cast<Eigen::Index>(x.size()));
  for (std::size_t k = 0; k < x.size(); ++k)
    tr.p_mm.col(static_cast<Eigen::Index>(k)) = Eigen::Vector3d(x[k], 0, 0);
  return tr;
}

TEST(Settling, HandComputedStabilisationTimeAndOvershoot) {
  // Band 0.1 mm, final position 0 (samples of the last 0.2 s are all 0).
  // x: t=0: 1.0, 0.1: 0.3, 0.2: 0.05, 0.3: -0.2, 0.4: 0.02, 0.5..1.0: 0.
  // First entry between t=0.1 (d=0.3) and 0.2 (d=0.05): u = 0.2/0.25 = 0.8 -> t = 0.18.
  // Last exit at t=0.3 (d=0.2), back in at t=0.4 (d=0.02): u = 0.1/0.18 -> t = 0.3555556.
  // Stabilisation time 0.3555556 - 0.18 = 0.1755556 s; overshoot = max d after entry = 0.2 mm.
  const Trajectory tr = along_x({0, .1, .2, .3, .4, .5, .6, .7, .8, .9, 1.0},
                                {1.0, 0.3, 0.05, -0.2, 0.02, 0, 0, 0, 0, 0, 0});
  const SettlingResult r = analyze_settling(tr);
  EXPECT_NEAR(r.t_first_entry_s, 0.18, 1e-12);
  EXPECT_NEAR(r.t_settled_s, 0.3555555556, 1e-9);
  EXPECT_NEAR(r.stabilisation_time_s, 0.1755555556, 1e-9);
  EXPECT_NEAR(r.overshoot_mm, 0.2, 1e-12);
}

TEST(Settling, NoOvershootWhenItStaysInside) {
  // Monotone approach: enters the band once between t = 0.1 and 0.2 and stays: t = 0, OV = 0.
  const Trajectory tr = along_x({0, .1, .2, .3, .4, .5}, {0.5, 0.3, 0.05, 0.01, 0, 0});
  const SettlingResult r = analyze_settling(tr);
  EXPECT_EQ(r.stabilisation_time_s, 0.0);
  EXPECT_EQ(r.overshoot_mm, 0.0);
}

TEST(Settling, NeverSettledIsAnError) {
  SettlingOptions o;
  o.final_window_s = 0.5;  // the final position is the mean of a still-moving window
  const Trajectory tr = along_x({0, .1, .2, .3, .4, .5}, {0, 1, 2, 3, 4, 5});
  EXPECT_THROW((void)analyze_settling(tr, o), Iso9283Error);
}

TEST(Settling, CombineMeanAndMax) {
  SettlingResult a;
  a.stabilisation_time_s = 0.2;
  a.overshoot_mm = 0.1;
  SettlingResult b;
  b.stabilisation_time_s = 0.4;
  b.overshoot_mm = 0.3;
  const SettlingSummary s = combine({a, b});  // defaults: time mean, overshoot max
  EXPECT_NEAR(s.stabilisation_time_s, 0.3, 1e-12);
  EXPECT_NEAR(s.overshoot_mm, 0.3, 1e-12);
  SettlingOptions o;
  o.overshoot_combination = CycleCombination::kMean;
  EXPECT_NEAR(combine({a, b}, o).overshoot_mm, 0.2, 1e-12);
}

TEST(PosingTime, HandComputedStep) {
  // Stationary at 0 until t = 0.2, step to 10 mm. Band 0.1.
  // Leaves the start band between t=0.2 (0) and 0.3 (3): u = 0.1/3 -> t_leave = 0.2033333.
  // Settles: last outside at t=0.4 (d = 3), inside at 0.5 (d = 0.05): u = 2.9/2.95 ->
  // t = 0.4983051. Posing time = 0.2949718 s.
  const Trajectory tr = along_x({0, .1, .2, .3, .4, .5, .6, .7, .8, .9, 1.0},
                                {0, 0, 0, 3, 7, 10.05, 10, 10, 10, 10, 10});
  const PosingTimeResult r = analyze_posing_time(tr);
  EXPECT_NEAR(r.t_leave_s, 0.2033333333, 1e-9);
  EXPECT_NEAR(r.t_settled_s, 0.4983050847, 1e-9);
  EXPECT_NEAR(r.posing_time_s, 0.2949717514, 1e-9);
  EXPECT_NEAR(r.step_mm, 10.0, 1e-12);
}

TEST(PosingTime, StepSeriesOfClause9) {
  EXPECT_EQ(minimum_posing_time_steps_mm(),
            (std::vector<double>{-10, 20, -50, 100, -200, 500, -1000}));
}

}  // namespace
}  // namespace cellbench::iso9283
