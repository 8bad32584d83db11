// Forward and inverse kinematics of the simulated KR16 (drivers/sim/krc), the simulated KRC's
// per-step cost: one FK per 1 ms simulation step for the truth history, and during LIN motions
// one IK per step, seeded with the previous step's solution.
#include <benchmark/benchmark.h>

#include "cellbench/sim_krc/kr16_kinematics.hpp"

namespace {

using cellbench::kuka::JointsDeg;
using cellbench::sim_krc::Kr16Kinematics;
using cellbench::sim_krc::Kr16Parameters;

constexpr JointsDeg kStart{10, -80, 95, 5, 40, 20};

void BM_Kr16Forward(benchmark::State& state) {
  const Kr16Kinematics k(Kr16Parameters::nominal());
  JointsDeg q = kStart;
  for (auto _ : state) {
    q[0] += 1e-3;
    benchmark::DoNotOptimize(k.forward(q));
  }
}
BENCHMARK(BM_Kr16Forward);

// A straight line in 0.25 mm steps (250 mm/s at the 1 ms step), each IK seeded with the previous
// solution, as MotionExecutor does along a LIN motion; back to the start every 1 000 steps.
void BM_Kr16InverseAlongLin(benchmark::State& state) {
  const Kr16Kinematics k(Kr16Parameters::nominal());
  const auto start = k.forward(kStart);
  auto target = start;
  JointsDeg q = kStart;
  int n = 0;
  for (auto _ : state) {
    if (++n == 1000) {
      n = 0;
      target = start;
      q = kStart;
    }
    target.x_mm += 0.25;
    target.z_mm -= 0.1;
    const auto sol = k.inverse(target, q);
    if (!sol) {
      state.SkipWithError("IK failed along the line");
      break;
    }
    q = *sol;
  }
}
BENCHMARK(BM_Kr16InverseAlongLin);

}  // namespace

BENCHMARK_MAIN();
