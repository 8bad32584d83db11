// Registration cost: cellbench's one-pass weighted Horn vs Eigen::umeyama(src, dst, false) on the
// same data in the same run. Run from a release build:
//   cmake --preset release && cmake --build --preset release --target bench_registration
//   build/release/bench/calib/bench_registration
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>

#include "cellbench/calib/point_registration.hpp"

namespace {

struct Data {
  Eigen::Matrix3Xd src;
  Eigen::Matrix3Xd dst;
};

Data make_data(Eigen::Index n) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(1200, -400, 2000);
  Data d{Eigen::Matrix3Xd(3, n), Eigen::Matrix3Xd(3, n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    d.src.col(i) =
        Eigen::Vector3d(1000, 0, 800) + 400 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    d.dst.col(i) = T * Eigen::Vector3d(d.src.col(i)) +
                   0.01 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  }
  return d;
}

void BM_CellbenchHorn(benchmark::State& state) {
  const Data d = make_data(state.range(0));
  for (auto _ : state) {
    auto e = cellbench::calib::estimate_rigid_transform(d.src, d.dst);
    benchmark::DoNotOptimize(e);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_CellbenchHornWithResiduals(benchmark::State& state) {
  const Data d = make_data(state.range(0));
  for (auto _ : state) {
    auto r = cellbench::calib::register_points(d.src, d.dst);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_EigenUmeyama(benchmark::State& state) {
  const Data d = make_data(state.range(0));
  for (auto _ : state) {
    Eigen::Matrix4d T = Eigen::umeyama(d.src, d.dst, false);
    benchmark::DoNotOptimize(T);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_CellbenchHorn)->Arg(5)->Arg(100)->Arg(10000)->Arg(1000000);
BENCHMARK(BM_EigenUmeyama)->Arg(5)->Arg(100)->Arg(10000)->Arg(1000000);
BENCHMARK(BM_CellbenchHornWithResiduals)->Arg(5)->Arg(100)->Arg(10000)->Arg(1000000);
