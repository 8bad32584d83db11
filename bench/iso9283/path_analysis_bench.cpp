// Path analysis (normal-plane association, AT/RT, AV/RV/FV) of 10 cycles x 10^6 samples against
// 1000 normal planes. Reports samples/s ("items_per_second"). Run from a release build:
//   cmake --preset release && cmake --build --preset release --target bench_iso9283_path -j2
//   build/release/bench/iso9283/bench_iso9283_path
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "cellbench/iso9283/path_characteristics.hpp"
#include "cellbench/iso9283/plane_crossing.hpp"

namespace {

using cellbench::iso9283::CommandPath;
using cellbench::iso9283::Trajectory;

constexpr int kCycles = 10;
constexpr Eigen::Index kSamples = 1'000'000;
constexpr std::size_t kPlanes = 1000;

// A 1386 mm diagonal (P2 -> P4 of a 1 m cube) at 1000 mm/s sampled at ~720 kHz, with 20 um
// tracker noise and a slow 0.1 mm lateral error, seeded.
const CommandPath& command() {
  static const CommandPath path = [] {
    CommandPath p = CommandPath::line({-400, -400, -400}, {400, 400, 400});
    p.set_velocity_mm_s(1000);
    return p;
  }();
  return path;
}

const std::vector<Trajectory>& cycles() {
  static const std::vector<Trajectory> data = [] {
    std::vector<Trajectory> out;
    std::mt19937 rng(9283);
    std::normal_distribution<double> noise(0.0, 0.02);
    const Eigen::Vector3d a(-400, -400, -400);
    const Eigen::Vector3d u = Eigen::Vector3d(1, 1, 1).normalized();
    const Eigen::Vector3d w = Eigen::Vector3d(1, -1, 0).normalized();
    const double L = command().length_mm();
    for (int c = 0; c < kCycles; ++c) {
      Trajectory tr;
      tr.cycle = c + 1;
      tr.t_s.resize(static_cast<std::size_t>(kSamples));
      tr.p_mm.resize(3, kSamples);
      for (Eigen::Index k = 0; k < kSamples; ++k) {
        const double s = L * static_cast<double>(k) / static_cast<double>(kSamples - 1);
        tr.t_s[static_cast<std::size_t>(k)] = s / 1000.0;
        tr.p_mm.col(k) = a + s * u + 0.1 * std::sin(s / 100.0 + c) * w +
                         Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      }
      out.push_back(std::move(tr));
    }
    return out;
  }();
  return data;
}

void BM_AnalyzePath_10x1e6_1000Planes(benchmark::State& state) {
  const auto& data = cycles();
  cellbench::iso9283::PathOptions opt;
  opt.planes = kPlanes;
  for (auto _ : state) {
    auto rep = cellbench::iso9283::analyze_path(command(), data, opt);
    benchmark::DoNotOptimize(rep.AT_p);
    if (rep.planes_used != kPlanes) state.SkipWithError("not every plane was associated");
  }
  state.SetItemsProcessed(state.iterations() * kCycles * kSamples);
  state.counters["planes"] = static_cast<double>(kPlanes);
}
BENCHMARK(BM_AnalyzePath_10x1e6_1000Planes)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AssociateOneCycle_1e6_1000Planes(benchmark::State& state) {
  const auto& tr = cycles().front();
  const auto planes = command().normal_planes(kPlanes);
  for (auto _ : state) {
    auto c = cellbench::iso9283::associate_crossings(tr, planes);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_AssociateOneCycle_1e6_1000Planes)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

namespace {

// Linear time: the same path sampled with N samples (the full length, coarser or finer).
void BM_AssociateScaling(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(state.range(0));
  const auto& full = cycles().front();
  Trajectory tr;
  tr.p_mm.resize(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index src = k * (kSamples - 1) / (n - 1);
    tr.t_s.push_back(full.t_s[static_cast<std::size_t>(src)]);
    tr.p_mm.col(k) = full.p_mm.col(src);
  }
  const auto planes = command().normal_planes(kPlanes);
  for (auto _ : state) {
    auto c = cellbench::iso9283::associate_crossings(tr, planes);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetComplexityN(n);
}
BENCHMARK(BM_AssociateScaling)
    ->Arg(100'000)
    ->Arg(300'000)
    ->Arg(1'000'000)
    ->Complexity(benchmark::oN);

}  // namespace
