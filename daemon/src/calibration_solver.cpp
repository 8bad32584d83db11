#include "cellbench/daemon/calibration_solver.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>

#include "calibration_eigen.hpp"
#include "cellbench/calib/joint_calibration.hpp"
#include "cellbench/calib/point_registration.hpp"
#include "cellbench/calib/registration_uncertainty.hpp"
#include "cellbench/calib/robust_registration.hpp"
#include "cellbench/calib/tool_calibration.hpp"

namespace cellbench::daemon {
namespace {

using detail::arr;
using detail::vec;

/// Residual cut of the robust joint solve, as the robust registration's (sqrt chi2_3 at 99.9 %).
constexpr double kRejectSigmas = 4.03;

template <int R, int C>
nlohmann::json matrix_json(const Eigen::Matrix<double, R, C>& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

Eigen::Vector3d sqrt_diag(const Eigen::Matrix3d& m) {
  return m.diagonal().cwiseMax(0.0).cwiseSqrt();
}

struct PoseData {
  std::vector<Eigen::Isometry3d> T_robot_flange;
  Eigen::Matrix3Xd p_tracker_mm;
};

PoseData pose_data(const std::vector<StationaryMeasurement>& ms) {
  PoseData d;
  d.p_tracker_mm.resize(3, static_cast<Eigen::Index>(ms.size()));
  for (std::size_t i = 0; i < ms.size(); ++i) {
    d.T_robot_flange.push_back(detail::flange_pose(ms[i].pose_robot));
    d.p_tracker_mm.col(static_cast<Eigen::Index>(i)) = vec(ms[i].p_tracker_mm);
  }
  return d;
}

template <typename Index>
Eigen::Matrix3Xd columns(const Eigen::Matrix3Xd& m, const std::vector<Index>& idx) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) {
    out.col(static_cast<Eigen::Index>(k)) = m.col(static_cast<Eigen::Index>(idx[k]));
  }
  return out;
}

/// Marker positions in the base frame for the given flange poses and tool offset.
Eigen::Matrix3Xd marker_points(const std::vector<Eigen::Isometry3d>& flanges,
                               const Eigen::Vector3d& tool) {
  Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(flanges.size()));
  for (std::size_t i = 0; i < flanges.size(); ++i) {
    p.col(static_cast<Eigen::Index>(i)) = flanges[i] * tool;
  }
  return p;
}

void set_registration(CellCalibration& c, const Eigen::Isometry3d& T) {
  c.q_tracker_robot = detail::quat_arr(Eigen::Quaterniond(T.linear()));
  c.t_tracker_robot_mm = arr(T.translation());
}

/// Residuals of every pose against (T, tool): the tracker-frame vector and its norm.
nlohmann::json residuals_json(const std::vector<StationaryMeasurement>& ms, const PoseData& d,
                              const Eigen::Isometry3d& T, const Eigen::Vector3d& tool,
                              const std::set<std::size_t>& rejected, double& max_mm) {
  nlohmann::json out = nlohmann::json::array();
  max_mm = 0.0;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Eigen::Vector3d r =
        d.p_tracker_mm.col(static_cast<Eigen::Index>(i)) - T * (d.T_robot_flange[i] * tool);
    const bool is_rejected = rejected.count(i) != 0;
    if (!is_rejected) max_mm = std::max(max_mm, r.norm());
    out.push_back({{"label", ms[i].label},
                   {"index", i},
                   {"residual_mm", r.norm()},
                   {"r_tracker_mm", arr(r)},
                   {"rejected", is_rejected}});
  }
  return out;
}

nlohmann::json rejected_json(const std::vector<StationaryMeasurement>& ms,
                             const std::vector<calib::RejectedPair>& rejected) {
  nlohmann::json out = nlohmann::json::array();
  for (const calib::RejectedPair& r : rejected) {
    out.push_back({{"label", ms[r.index].label},
                   {"index", r.index},
                   {"residual_mm", r.residual_mm},
                   {"sigmas", r.sigmas},
                   {"reason", r.reason}});
  }
  return out;
}

/// Predicted 1-sigma 3-D error of T * p at `p` from the 6x6 (rotation, translation) covariance.
double mapped_error_mm(const Eigen::Matrix<double, 6, 6>& cov6, const Eigen::Isometry3d& T,
                       const Eigen::Vector3d& p) {
  calib::RegistrationCovariance rc;
  rc.covariance = cov6;
  return std::sqrt(std::max(0.0, calib::mapped_point_covariance(rc, T, p).trace()));
}

CalibrationOutcome solve_base(const CalibrationRequest& req, const PoseData& d) {
  const std::vector<StationaryMeasurement>& ms = req.measurements;
  const Eigen::Vector3d tool = vec(req.p_flange_tool_mm);
  const Eigen::Matrix3Xd p_robot = marker_points(d.T_robot_flange, tool);

  calib::RegistrationResult fit;
  double sigma = 0.0;
  std::vector<std::size_t> inliers;
  std::set<std::size_t> rejected;
  nlohmann::json rejected_list = nlohmann::json::array();
  if (req.robust) {
    const calib::RobustRegistrationResult r =
        calib::register_points_robust(p_robot, d.p_tracker_mm);
    fit = r;
    sigma = r.sigma_mm;
    for (const calib::RejectedPair& p : r.rejected) rejected.insert(p.index);
    rejected_list = rejected_json(ms, r.rejected);
  } else {
    fit = calib::register_points(p_robot, d.p_tracker_mm);
    sigma = calib::sigma_from_residuals_mm(fit.sse_mm2, ms.size());
  }
  for (std::size_t i = 0; i < ms.size(); ++i) {
    if (rejected.count(i) == 0) inliers.push_back(i);
  }
  const Eigen::Matrix3Xd p_in = columns(p_robot, inliers);
  const calib::RegistrationCovariance cov =
      calib::registration_covariance(p_in, fit.T_tracker_robot, sigma);

  CalibrationOutcome out;
  CellCalibration& c = out.calibration;
  set_registration(c, fit.T_tracker_robot);
  c.p_flange_tool_mm = req.p_flange_tool_mm;
  c.std_rotation_rad = arr(sqrt_diag(cov.rotation_rad2));
  c.std_translation_mm = arr(sqrt_diag(cov.translation_mm2));
  c.rms_mm = fit.rms_mm;
  Eigen::Matrix3Xd target(3, 1);
  target.col(0) = vec(req.cube_centre_robot_mm);
  c.tre_mm = calib::predicted_tre_mm(p_in, std::sqrt(3.0) * sigma, target).front();

  double max_mm = 0.0;
  out.result = c.to_json();
  out.result["residuals"] = residuals_json(ms, d, fit.T_tracker_robot, tool, rejected, max_mm);
  out.result["max_mm"] = max_mm;
  out.result["sigma_mm"] = sigma;
  out.result["eigen_gap"] = fit.eigen_gap;
  out.result["scale_ratio"] = fit.scale_ratio;
  out.result["rejected"] = rejected_list;
  out.result["covariance"] = matrix_json(cov.covariance);
  out.result["covariance_order"] = "rotation_rad[3] (left perturbation), translation_mm[3]";
  out.result["tool_estimated"] = false;
  return out;
}

CalibrationOutcome solve_tool(const CalibrationRequest& req, const PoseData& d) {
  if (!req.base) {
    throw std::invalid_argument(
        "tool calibration needs a known base registration (run a base "
        "or joint calibration first)");
  }
  const Eigen::Isometry3d T = detail::T_tracker_robot(*req.base);
  const calib::ToolCalibrationResult r = calib::calibrate_tool(d.T_robot_flange, d.p_tracker_mm, T);

  CalibrationOutcome out;
  CellCalibration& c = out.calibration;
  c = *req.base;
  c.id.reset();
  c.p_flange_tool_mm = arr(r.p_flange_tool_mm);
  c.std_p_flange_tool_mm = arr(r.std_p_flange_tool_mm);
  c.rms_mm = r.rms_mm;

  double max_mm = 0.0;
  out.result = c.to_json();
  out.result["residuals"] = residuals_json(req.measurements, d, T, r.p_flange_tool_mm, {}, max_mm);
  out.result["max_mm"] = r.max_mm;
  out.result["sigma_mm"] = r.sigma_mm;
  out.result["rejected"] = nlohmann::json::array();
  out.result["base_calibration_id"] = req.base->id ? nlohmann::json(*req.base->id) : nullptr;
  out.result["tool_estimated"] = true;
  return out;
}

CalibrationOutcome solve_joint(const CalibrationRequest& req, const PoseData& d) {
  const std::vector<StationaryMeasurement>& ms = req.measurements;
  const std::size_t n = ms.size();
  std::set<std::size_t> rejected;
  std::vector<calib::RejectedPair> rejected_pairs;
  if (req.robust) {
    // Gross outliers first, from a robust base registration with the nominal tool; then the joint
    // fit on the inliers, re-deciding every pose against it until the inlier set is stable.
    const calib::RobustRegistrationResult r = calib::register_points_robust(
        marker_points(d.T_robot_flange, vec(req.p_flange_tool_mm)), d.p_tracker_mm);
    for (const calib::RejectedPair& p : r.rejected) rejected.insert(p.index);
  }

  const auto residual = [&](const calib::JointCalibrationResult& f, std::size_t i) {
    return (d.p_tracker_mm.col(static_cast<Eigen::Index>(i)) -
            f.T_tracker_robot * (d.T_robot_flange[i] * f.p_flange_tool_mm))
        .norm();
  };
  calib::JointCalibrationResult fit;
  for (int pass = 0;; ++pass) {
    std::vector<std::size_t> in;
    std::vector<Eigen::Isometry3d> flanges;
    for (std::size_t i = 0; i < n; ++i) {
      if (rejected.count(i) != 0) continue;
      in.push_back(i);
      flanges.push_back(d.T_robot_flange[i]);
    }
    fit = calib::calibrate_joint(flanges, columns(d.p_tracker_mm, in));
    if (!req.robust) break;
    const double sigma = std::max(fit.sigma_mm, 1e-6);
    std::set<std::size_t> next;
    for (std::size_t i = 0; i < n; ++i) {
      if (residual(fit, i) > kRejectSigmas * sigma) next.insert(i);
    }
    if (next == rejected || pass == 9) break;
    rejected = std::move(next);
  }
  const double sigma = std::max(fit.sigma_mm, 1e-6);
  for (std::size_t i : rejected) {
    const double res = residual(fit, i);
    std::ostringstream why;
    why << "residual " << res << " mm = " << res / sigma << " sigma (sigma " << sigma
        << " mm) exceeds the " << kRejectSigmas << " sigma cut of the joint fit";
    rejected_pairs.push_back({i, res, res / sigma, why.str()});
  }

  CalibrationOutcome out;
  CellCalibration& c = out.calibration;
  set_registration(c, fit.T_tracker_robot);
  c.p_flange_tool_mm = arr(fit.p_flange_tool_mm);
  c.std_rotation_rad = arr(fit.std_rotation_rad);
  c.std_translation_mm = arr(fit.std_translation_mm);
  c.std_p_flange_tool_mm = arr(fit.std_p_flange_tool_mm);
  c.rms_mm = fit.rms_mm;
  const Eigen::Matrix<double, 6, 6> cov6 = fit.covariance.topLeftCorner<6, 6>();
  c.tre_mm = mapped_error_mm(cov6, fit.T_tracker_robot, vec(req.cube_centre_robot_mm));

  double max_mm = 0.0;
  out.result = c.to_json();
  out.result["residuals"] =
      residuals_json(ms, d, fit.T_tracker_robot, fit.p_flange_tool_mm, rejected, max_mm);
  out.result["max_mm"] = max_mm;
  out.result["sigma_mm"] = fit.sigma_mm;
  out.result["relative_singular_value"] = fit.relative_singular_value;
  out.result["iterations"] = fit.iterations;
  out.result["rejected"] = rejected_json(ms, rejected_pairs);
  out.result["covariance"] = matrix_json(fit.covariance);
  out.result["covariance_order"] =
      "rotation_rad[3] (left perturbation), translation_mm[3], p_flange_tool_mm[3]";
  out.result["tool_estimated"] = true;
  return out;
}

}  // namespace

CalibrationOutcome solve_calibration(const CalibrationRequest& request) {
  const PoseData d = pose_data(request.measurements);
  CalibrationOutcome out;
  switch (request.kind) {
    case CalibrationKind::kBase:
      out = solve_base(request, d);
      break;
    case CalibrationKind::kTool:
      out = solve_tool(request, d);
      break;
    case CalibrationKind::kJoint:
      out = solve_joint(request, d);
      break;
  }
  out.result["kind"] = to_string(request.kind);
  out.result["poses"] = request.measurements.size();
  out.result["robust"] = request.robust;
  out.result["cube_centre_robot_mm"] = request.cube_centre_robot_mm;
  return out;
}

std::string to_string(CalibrationKind kind) {
  switch (kind) {
    case CalibrationKind::kBase:
      return "base";
    case CalibrationKind::kTool:
      return "tool";
    case CalibrationKind::kJoint:
      return "joint";
  }
  return "joint";
}

std::optional<CalibrationKind> calibration_kind_from_string(const std::string& name) {
  if (name == "base") return CalibrationKind::kBase;
  if (name == "tool") return CalibrationKind::kTool;
  if (name == "joint") return CalibrationKind::kJoint;
  return std::nullopt;
}

}  // namespace cellbench::daemon
