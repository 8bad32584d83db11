#include "cellbench/daemon/calibration_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "cellbench/calib/calib_error.hpp"
#include "synthetic_measurements.hpp"

namespace cellbench::daemon {
namespace {

using test::a3;
using test::v3;

constexpr double kNoise = 0.02;  // mm per axis, an averaged tracker measurement

CalibrationRequest request(CalibrationKind kind, std::vector<StationaryMeasurement> ms) {
  CalibrationRequest r;
  r.kind = kind;
  r.measurements = std::move(ms);
  r.p_flange_tool_mm = test::kNominalTool;
  r.cube_centre_robot_mm = a3(test::kCubeCentre);
  return r;
}

double rotation_error_rad(const CellCalibration& a, const CellCalibration& b) {
  return Eigen::AngleAxisd(test::iso(a).linear() * test::iso(b).linear().transpose()).angle();
}

/// Error of the estimated registration at the cube centre (3-D, mm): what the TRE predicts.
double centre_error_mm(const CellCalibration& est, const CellCalibration& truth) {
  return (test::iso(est) * test::kCubeCentre - test::iso(truth) * test::kCubeCentre).norm();
}

void expect_residual_json(const nlohmann::json& result, std::size_t poses) {
  ASSERT_TRUE(result.contains("residuals"));
  ASSERT_EQ(result["residuals"].size(), poses);
  for (const auto& r : result["residuals"]) {
    EXPECT_TRUE(r["label"].is_string());
    EXPECT_TRUE(r["residual_mm"].is_number());
    ASSERT_EQ(r["r_tracker_mm"].size(), 3U);
    EXPECT_NEAR(std::hypot(r["r_tracker_mm"][0].get<double>(), r["r_tracker_mm"][1].get<double>(),
                           r["r_tracker_mm"][2].get<double>()),
                r["residual_mm"].get<double>(), 1e-12);
  }
  EXPECT_EQ(result["poses"], poses);
  for (const char* key : {"max_mm", "sigma_mm", "rms_mm", "tre_mm", "q_tracker_robot",
                          "t_tracker_robot_mm", "p_flange_tool_mm", "rejected", "kind"}) {
    EXPECT_TRUE(result.contains(key)) << key;
  }
}

TEST(CalibrationSolver, JointRecoversBaseAndToolWithinThePredictedStd) {
  const CellCalibration truth = test::truth();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const CalibrationOutcome o = solve_calibration(
        request(CalibrationKind::kJoint, test::measurements(truth, seed, kNoise)));
    const CellCalibration& c = o.calibration;
    EXPECT_FALSE(c.id.has_value());
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(c.p_flange_tool_mm[k], truth.p_flange_tool_mm[k], 5 * c.std_p_flange_tool_mm[k]);
      EXPECT_NEAR(c.t_tracker_robot_mm[k], truth.t_tracker_robot_mm[k],
                  5 * c.std_translation_mm[k]);
      EXPECT_GT(c.std_p_flange_tool_mm[k], 0.0);
    }
    EXPECT_LT(rotation_error_rad(c, truth), 5 * v3(c.std_rotation_rad).norm());
    // rms ~ noise * sqrt(3 (N - 3) / N) per 3-D residual; sigma estimates the per-axis noise.
    EXPECT_NEAR(o.result["sigma_mm"].get<double>(), kNoise, 0.5 * kNoise);
    EXPECT_GT(c.tre_mm, 0.0);
    EXPECT_LT(centre_error_mm(c, truth), 4 * c.tre_mm) << "seed " << seed;
    expect_residual_json(o.result, 24);
    EXPECT_EQ(o.result["kind"], "joint");
    EXPECT_EQ(o.result["covariance"].size(), 9U);
    EXPECT_GT(o.result["relative_singular_value"].get<double>(), 1e-3);
    EXPECT_TRUE(o.result["rejected"].empty());
    // The stored result reads back as the calibration.
    const CellCalibration back = CellCalibration::from_json(o.result);
    EXPECT_EQ(back.p_flange_tool_mm, c.p_flange_tool_mm);
  }
}

TEST(CalibrationSolver, BaseWithTheKnownToolRecoversTheRegistration) {
  const CellCalibration truth = test::truth();
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    CalibrationRequest req =
        request(CalibrationKind::kBase, test::measurements(truth, seed, kNoise));
    req.p_flange_tool_mm = truth.p_flange_tool_mm;
    const CalibrationOutcome o = solve_calibration(req);
    const CellCalibration& c = o.calibration;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(c.t_tracker_robot_mm[k], truth.t_tracker_robot_mm[k],
                  5 * c.std_translation_mm[k]);
    }
    EXPECT_EQ(c.p_flange_tool_mm, truth.p_flange_tool_mm);
    EXPECT_LT(rotation_error_rad(c, truth), 5 * v3(c.std_rotation_rad).norm());
    EXPECT_LT(centre_error_mm(c, truth), 4 * c.tre_mm) << "seed " << seed;
    // FWM TRE at the centre of a 24-point spread: about FLE / sqrt(N) = sqrt(3) 0.02 / sqrt(24).
    EXPECT_NEAR(c.tre_mm, std::sqrt(3.0) * kNoise / std::sqrt(24.0), 0.5 * c.tre_mm);
    expect_residual_json(o.result, 24);
    EXPECT_EQ(o.result["kind"], "base");
    EXPECT_EQ(o.result["covariance"].size(), 6U);
  }
}

TEST(CalibrationSolver, BaseWithAWrongToolShowsInTheResiduals) {
  const CellCalibration truth = test::truth();
  CalibrationRequest req = request(CalibrationKind::kBase, test::measurements(truth, 3, kNoise));
  req.p_flange_tool_mm = test::kNominalTool;  // 4.1 mm off the true marker offset
  const CalibrationOutcome o = solve_calibration(req);
  EXPECT_GT(o.result["sigma_mm"].get<double>(), 10 * kNoise);
}

TEST(CalibrationSolver, ToolWithTheKnownBaseRecoversTheOffset) {
  const CellCalibration truth = test::truth();
  CellCalibration base = truth;
  base.p_flange_tool_mm = test::kNominalTool;
  base.id = 7;
  base.tre_mm = 0.01;
  CalibrationRequest req = request(CalibrationKind::kTool, test::measurements(truth, 4, kNoise));
  req.base = base;
  const CalibrationOutcome o = solve_calibration(req);
  const CellCalibration& c = o.calibration;
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(c.p_flange_tool_mm[k], truth.p_flange_tool_mm[k], 5 * c.std_p_flange_tool_mm[k]);
    EXPECT_LT(c.std_p_flange_tool_mm[k], 0.01);  // sigma / sqrt(24)
    EXPECT_EQ(c.t_tracker_robot_mm[k], base.t_tracker_robot_mm[k]);
  }
  EXPECT_FALSE(c.id.has_value());
  EXPECT_EQ(c.tre_mm, 0.01);  // the base's, unchanged
  EXPECT_EQ(o.result["base_calibration_id"], 7);
  expect_residual_json(o.result, 24);
}

TEST(CalibrationSolver, ToolWithoutABaseIsRejected) {
  const CalibrationRequest req =
      request(CalibrationKind::kTool, test::measurements(test::truth(), 4, kNoise));
  EXPECT_THROW((void)solve_calibration(req), std::invalid_argument);
}

/// 20 % gross outliers (5..30 mm: reflections, mis-associated frames) at known poses.
std::vector<StationaryMeasurement> with_outliers(std::vector<StationaryMeasurement> ms,
                                                 std::set<std::size_t>& bad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mag(5.0, 30.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t i = 2; i < ms.size(); i += 5) {
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    ms[i].p_tracker_mm = a3(v3(ms[i].p_tracker_mm) + mag(rng) * dir);
    bad.insert(i);
  }
  return ms;
}

/// Every outlier is rejected; a clean pose may fall beyond the 4.03 sigma (99.9 %) cut of a scale
/// estimated from ~24 inliers now and then, so at most one false rejection is allowed.
void expect_rejected(const std::set<std::size_t>& rejected, const std::set<std::size_t>& bad) {
  std::size_t extra = 0;
  for (std::size_t i : bad) EXPECT_EQ(rejected.count(i), 1U) << "outlier " << i << " kept";
  for (std::size_t i : rejected) extra += bad.count(i) == 0 ? 1 : 0;
  EXPECT_LE(extra, 1U);
}

std::set<std::size_t> rejected_indices(const nlohmann::json& result) {
  std::set<std::size_t> out;
  for (const auto& r : result["rejected"]) {
    out.insert(r["index"].get<std::size_t>());
    EXPECT_FALSE(r["reason"].get<std::string>().empty());
    EXPECT_TRUE(r["label"].is_string());
  }
  return out;
}

TEST(CalibrationSolver, RobustBaseRejectsTheOutliersAndRecoversTheRegistration) {
  const CellCalibration truth = test::truth();
  for (std::uint64_t seed = 21; seed <= 23; ++seed) {
    std::set<std::size_t> bad;
    CalibrationRequest req =
        request(CalibrationKind::kBase,
                with_outliers(test::measurements(truth, seed, kNoise, 30), bad, seed));
    req.p_flange_tool_mm = truth.p_flange_tool_mm;
    req.robust = true;
    const CalibrationOutcome robust = solve_calibration(req);
    expect_rejected(rejected_indices(robust.result), bad);
    EXPECT_LT(centre_error_mm(robust.calibration, truth), 4 * robust.calibration.tre_mm);
    EXPECT_NEAR(robust.result["sigma_mm"].get<double>(), kNoise, 0.5 * kNoise);
    expect_residual_json(robust.result, 30);
    for (std::size_t i : bad) EXPECT_TRUE(robust.result["residuals"][i]["rejected"].get<bool>());

    req.robust = false;
    const CalibrationOutcome plain = solve_calibration(req);
    EXPECT_GT(centre_error_mm(plain.calibration, truth), 10 * robust.calibration.tre_mm);
  }
}

TEST(CalibrationSolver, RobustJointRejectsTheOutliersAndRecoversBaseAndTool) {
  const CellCalibration truth = test::truth();
  for (std::uint64_t seed = 31; seed <= 33; ++seed) {
    std::set<std::size_t> bad;
    CalibrationRequest req =
        request(CalibrationKind::kJoint,
                with_outliers(test::measurements(truth, seed, kNoise, 30), bad, seed));
    req.robust = true;  // the nominal tool (4.1 mm off) seeds the outlier search
    const CalibrationOutcome o = solve_calibration(req);
    const CellCalibration& c = o.calibration;
    expect_rejected(rejected_indices(o.result), bad);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(c.p_flange_tool_mm[k], truth.p_flange_tool_mm[k], 5 * c.std_p_flange_tool_mm[k]);
      EXPECT_NEAR(c.t_tracker_robot_mm[k], truth.t_tracker_robot_mm[k],
                  5 * c.std_translation_mm[k]);
    }
    EXPECT_LT(centre_error_mm(c, truth), 4 * c.tre_mm);
    expect_residual_json(o.result, 30);

    req.robust = false;
    const CalibrationOutcome plain = solve_calibration(req);
    EXPECT_GT((v3(plain.calibration.p_flange_tool_mm) - v3(truth.p_flange_tool_mm)).norm(),
              10 * v3(c.std_p_flange_tool_mm).norm());
  }
}

TEST(CalibrationSolver, PureTranslationsAreUnidentifiable) {
  auto ms = test::measurements(test::truth(), 5, kNoise);
  for (auto& m : ms) {
    m.pose_robot[3] = 0.0;
    m.pose_robot[4] = -45.0;
    m.pose_robot[5] = 180.0;
  }
  try {
    (void)solve_calibration(request(CalibrationKind::kJoint, ms));
    FAIL() << "no error";
  } catch (const calib::CalibError& e) {
    EXPECT_EQ(e.kind(), calib::CalibErrorKind::kUnidentifiable) << e.what();
  }
  ms.resize(2);
  EXPECT_THROW((void)solve_calibration(request(CalibrationKind::kBase, ms)), calib::CalibError);
}

TEST(CalibrationSolver, KindNames) {
  for (CalibrationKind k :
       {CalibrationKind::kBase, CalibrationKind::kTool, CalibrationKind::kJoint}) {
    EXPECT_EQ(calibration_kind_from_string(to_string(k)), k);
  }
  EXPECT_FALSE(calibration_kind_from_string("validate").has_value());
}

}  // namespace
}  // namespace cellbench::daemon
