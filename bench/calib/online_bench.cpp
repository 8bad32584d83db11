// Online accumulator cost: one O(1) add, one re-solve (4x4 eigenproblem), both together, and the
// drift-test innovation. Run from a release build:
//   cmake --preset release && cmake --build --preset release --target bench_online_registration
//   build/release/bench/calib/bench_online_registration
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "cellbench/calib/online_registration.hpp"

namespace {

using cellbench::calib::OnlineRegistration;
using cellbench::calib::OnlineRegistrationOptions;

struct Pairs {
  std::vector<Eigen::Vector3d> x;
  std::vector<Eigen::Vector3d> y;
};

Pairs make_pairs(std::size_t n) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> gauss(0.0, 0.05);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(1200, -400, 2000);
  Pairs p;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x =
        Eigen::Vector3d(1000, 0, 800) + 400 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    p.x.push_back(x);
    p.y.push_back(T * x + Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
  }
  return p;
}

OnlineRegistrationOptions options_for(int mode) {
  OnlineRegistrationOptions o;
  if (mode == 1) o.window = 1000;
  if (mode == 2) o.forgetting_factor = 0.999;
  return o;
}

const char* mode_name(int mode) {
  return mode == 0 ? "unbounded" : mode == 1 ? "window=1000" : "forgetting=0.999";
}

void BM_OnlineAdd(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  const Pairs p = make_pairs(4096);
  OnlineRegistration acc(options_for(mode));
  std::size_t i = 0;
  for (auto _ : state) {
    acc.add(p.x[i], p.y[i]);
    i = (i + 1) & 4095;
  }
  benchmark::DoNotOptimize(acc.moments());
  state.SetLabel(mode_name(mode));
}
BENCHMARK(BM_OnlineAdd)->Arg(0)->Arg(1)->Arg(2);

void BM_OnlineSolve(benchmark::State& state) {
  const Pairs p = make_pairs(1000);
  OnlineRegistration acc;
  for (std::size_t i = 0; i < p.x.size(); ++i) acc.add(p.x[i], p.y[i]);
  for (auto _ : state) {
    const auto& e = acc.solve();
    benchmark::DoNotOptimize(&e);
  }
}
BENCHMARK(BM_OnlineSolve);

void BM_OnlineAddAndSolve(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  const Pairs p = make_pairs(4096);
  OnlineRegistration acc(options_for(mode));
  for (std::size_t i = 0; i < 1000; ++i) acc.add(p.x[i], p.y[i]);
  std::size_t i = 0;
  for (auto _ : state) {
    acc.add(p.x[i], p.y[i]);
    const auto& e = acc.solve();
    benchmark::DoNotOptimize(&e);
    i = (i + 1) & 4095;
  }
  state.SetLabel(mode_name(mode));
}
BENCHMARK(BM_OnlineAddAndSolve)->Arg(0)->Arg(1)->Arg(2);

void BM_OnlineInnovation(benchmark::State& state) {
  const Pairs p = make_pairs(4096);
  OnlineRegistration acc;
  for (std::size_t i = 0; i < 1000; ++i) acc.add(p.x[i], p.y[i]);
  acc.solve();
  std::size_t i = 0;
  for (auto _ : state) {
    auto inn = acc.innovation(p.x[i], p.y[i]);
    benchmark::DoNotOptimize(inn);
    i = (i + 1) & 4095;
  }
}
BENCHMARK(BM_OnlineInnovation);

}  // namespace
