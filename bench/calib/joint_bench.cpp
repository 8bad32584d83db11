// Joint base + tool solve (alternation start + Levenberg-Marquardt) for 50 and 1000 poses, and the
// robust registration and time alignment for scale. Run from a release build:
//   cmake --preset release && cmake --build --preset release --target bench_joint_calibration
//   build/release/bench/calib/bench_joint_calibration
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "cellbench/calib/joint_calibration.hpp"
#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/calib/robust_registration.hpp"
#include "cellbench/calib/time_alignment.hpp"

namespace {

namespace calib = cellbench::calib;

struct Poses {
  std::vector<Eigen::Isometry3d> flange;
  Eigen::Matrix3Xd tracker;
};

Poses make_poses(int n) {
  std::mt19937_64 rng(777);
  std::normal_distribution<double> gauss(0.0, 0.05);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(1200, -400, 2000);
  const Eigen::Vector3d tool(10, -20, 150);
  Poses p;
  p.tracker.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d F =
        calib::pose_from_kuka_xyzabc(1000 + 300 * uni(rng), 300 * uni(rng), 1000 + 300 * uni(rng),
                                     40 * uni(rng), 40 * uni(rng), 180 + 40 * uni(rng));
    p.flange.push_back(F);
    p.tracker.col(i) = T * (F * tool) + Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  }
  return p;
}

void BM_JointSolve(benchmark::State& state) {
  const Poses p = make_poses(static_cast<int>(state.range(0)));
  int iterations = 0;
  for (auto _ : state) {
    const auto r = calib::calibrate_joint(p.flange, p.tracker);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.p_flange_tool_mm);
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_JointSolve)->Arg(50)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_RobustRegistration(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 0.05);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized().toRotationMatrix();
  Eigen::Matrix3Xd x(3, n), y(3, n);
  for (int i = 0; i < n; ++i) {
    x.col(i) = Eigen::Vector3d(1000, 0, 800) + 400 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    y.col(i) = T * Eigen::Vector3d(x.col(i)) + Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    if (i % 5 == 0) y.col(i) += Eigen::Vector3d(20, -10, 5);  // 20 % outliers
  }
  for (auto _ : state) {
    const auto r = calib::register_points_robust(x, y);
    benchmark::DoNotOptimize(r.T_tracker_robot);
  }
}
BENCHMARK(BM_RobustRegistration)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_TimeAlignment20s(benchmark::State& state) {
  auto path = [](double t) {
    return Eigen::Vector3d(
        150 * std::sin(2.0 * M_PI * 0.31 * t) + 40 * std::sin(2.0 * M_PI * 1.3 * t),
        120 * std::sin(2.0 * M_PI * 0.47 * t), 80 * std::sin(2.0 * M_PI * 0.23 * t));
  };
  std::vector<double> tr, tt;
  Eigen::Matrix3Xd pr(3, 5000), pt(3, 8000);
  for (int i = 0; i < 5000; ++i) {
    tr.push_back(i / 250.0);
    pr.col(i) = path(tr.back());
  }
  for (int i = 0; i < 8000; ++i) {
    tt.push_back(i / 400.0);
    pt.col(i) = path(tt.back() - 0.0125);
  }
  for (auto _ : state) {
    const auto r = calib::estimate_latency(tr, pr, tt, pt);
    benchmark::DoNotOptimize(r.latency_s);
  }
}
BENCHMARK(BM_TimeAlignment20s)->Unit(benchmark::kMillisecond);

}  // namespace
