#include "cellbench/cli/calib_commands.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>
#include <string>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/joint_calibration.hpp"
#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/calib/point_registration.hpp"
#include "cellbench/calib/robust_registration.hpp"
#include "cellbench/calib/tool_calibration.hpp"
#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/csv_table.hpp"
#include "cellbench/cli/pose_table.hpp"

namespace cellbench::cli {
namespace {

struct PairTable {
  Eigen::Matrix3Xd p_robot_mm;
  Eigen::Matrix3Xd p_tracker_mm;
  Eigen::VectorXd weights;  // empty when the file has no weight column
  std::vector<std::size_t> lines;
};

PairTable read_pairs(const std::string& path) {
  const CsvTable csv = CsvTable::read_file(path);
  const std::size_t cols[6] = {csv.require_column("robot_x"),   csv.require_column("robot_y"),
                               csv.require_column("robot_z"),   csv.require_column("tracker_x"),
                               csv.require_column("tracker_y"), csv.require_column("tracker_z")};
  const auto weight_col = csv.find_column("weight");
  const auto n = static_cast<Eigen::Index>(csv.row_count());
  PairTable t;
  t.p_robot_mm.resize(3, n);
  t.p_tracker_mm.resize(3, n);
  if (weight_col) t.weights.resize(n);
  for (std::size_t r = 0; r < csv.row_count(); ++r) {
    const auto i = static_cast<Eigen::Index>(r);
    for (int k = 0; k < 3; ++k) {
      t.p_robot_mm(k, i) = csv.number(r, cols[k]);
      t.p_tracker_mm(k, i) = csv.number(r, cols[k + 3]);
    }
    if (weight_col) {
      const double w = csv.number(r, *weight_col);
      if (!(w > 0.0)) {
        throw CsvError(path + ":" + std::to_string(csv.line_of(r)) +
                       ": column 'weight': weights must be positive, got " +
                       csv.text(r, *weight_col));
      }
      t.weights(i) = w;
    }
    t.lines.push_back(csv.line_of(r));
  }
  return t;
}

nlohmann::json matrix_json(const Eigen::Matrix3d& R) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
  return rows;
}

nlohmann::json base_json(const calib::RegistrationResult& res) {
  const Eigen::Vector3d t = res.T_tracker_robot.translation();
  const Eigen::Quaterniond& q = res.q_tracker_robot;
  return nlohmann::json{
      {"R", matrix_json(res.T_tracker_robot.linear())},
      {"t", {t.x(), t.y(), t.z()}},
      {"quaternion", {q.w(), q.x(), q.y(), q.z()}},
      {"n", res.n},
      {"rms_mm", res.rms_mm},
      {"max_mm", res.max_mm},
      {"residuals_mm", res.residuals_mm},
      {"eigen_gap", res.eigen_gap},
      {"scale_ratio", res.scale_ratio},
  };
}

void print_base_text(std::ostream& out, const calib::RegistrationResult& res,
                     const PairTable& pairs) {
  const Eigen::Matrix3d R = res.T_tracker_robot.linear();
  const Eigen::Vector3d t = res.T_tracker_robot.translation();
  const Eigen::AngleAxisd aa(res.q_tracker_robot);
  std::ostringstream s;
  s << std::fixed;
  s << "Base registration (Horn, " << (pairs.weights.size() ? "weighted" : "unweighted") << "), "
    << res.n << " pairs\n";
  s << "T_tracker_robot (p_tracker = R * p_robot + t, mm):\n";
  for (int r = 0; r < 3; ++r) {
    s << "  [" << std::setprecision(6);
    for (int c = 0; c < 3; ++c) s << std::setw(10) << R(r, c);
    s << "  " << std::setprecision(4) << std::setw(12) << t(r) << " ]\n";
  }
  s << "  [" << std::setprecision(6) << std::setw(10) << 0.0 << std::setw(10) << 0.0
    << std::setw(10) << 0.0 << "  " << std::setprecision(4) << std::setw(12) << 1.0 << " ]\n";
  const Eigen::Quaterniond& q = res.q_tracker_robot;
  s << std::setprecision(6) << "quaternion (w x y z): " << q.w() << " " << q.x() << " " << q.y()
    << " " << q.z() << "\n";
  s << std::setprecision(4) << "rotation: " << aa.angle() * 180.0 / M_PI << " deg about ["
    << std::setprecision(6) << aa.axis().x() << " " << aa.axis().y() << " " << aa.axis().z()
    << "]\n";
  s << std::setprecision(4) << "residuals: rms " << res.rms_mm << " mm, max " << res.max_mm
    << " mm\n";
  for (std::size_t i = 0; i < res.residuals_mm.size(); ++i) {
    s << "  pair " << std::setw(3) << i + 1 << " (line " << pairs.lines[i]
      << "): " << std::setprecision(4) << res.residuals_mm[i] << " mm\n";
  }
  s << std::setprecision(6) << "eigen gap " << res.eigen_gap << ", scale ratio " << res.scale_ratio
    << "\n";
  out << s.str();
}

/// Options of `calib base` beyond the input file.
struct BaseOptions {
  bool json = false;
  bool robust = false;
  std::string loss = "tukey";
};

void print_rejected_text(std::ostream& out, const calib::RobustRegistrationResult& res,
                         const PairTable& pairs, const std::string& loss) {
  std::ostringstream s;
  s << std::setprecision(4);
  s << "robust fit (" << loss << " IRLS from a least-median-of-squares start): sigma "
    << res.sigma_mm << " mm, " << res.rejected.size() << " of " << pairs.lines.size()
    << " pairs rejected\n";
  for (const auto& r : res.rejected) {
    s << "  rejected pair " << r.index + 1 << " (line " << pairs.lines[r.index] << "): " << r.reason
      << "\n";
  }
  out << s.str();
}

int run_calib_base(CommandContext& ctx, const std::string& pairs_path, const BaseOptions& opt) {
  try {
    const PairTable pairs = read_pairs(pairs_path);
    if (opt.robust) {
      if (pairs.weights.size() != 0) {
        ctx.err << "cellbench calib base: " << pairs_path
                << ": --robust computes its own weights; remove the weight column\n";
        return kExitDataError;
      }
      calib::RobustRegistrationOptions ro;
      ro.loss = opt.loss == "huber" ? calib::RobustLoss::kHuber : calib::RobustLoss::kTukey;
      const calib::RobustRegistrationResult res =
          calib::register_points_robust(pairs.p_robot_mm, pairs.p_tracker_mm, ro);
      if (opt.json) {
        nlohmann::json j = base_json(res);
        nlohmann::json rejected = nlohmann::json::array();
        for (const auto& r : res.rejected) {
          rejected.push_back({{"row", r.index + 1},
                              {"line", pairs.lines[r.index]},
                              {"residual_mm", r.residual_mm},
                              {"sigmas", r.sigmas},
                              {"reason", r.reason}});
        }
        j["robust"] = {{"loss", opt.loss},
                       {"sigma_mm", res.sigma_mm},
                       {"iterations", res.iterations},
                       {"rejected", rejected},
                       {"weights", res.weights}};
        ctx.out << j.dump() << "\n";
      } else {
        print_base_text(ctx.out, res, pairs);
        print_rejected_text(ctx.out, res, pairs, opt.loss);
      }
      return kExitOk;
    }
    const calib::RegistrationResult res =
        calib::register_points(pairs.p_robot_mm, pairs.p_tracker_mm, pairs.weights);
    if (opt.json) {
      ctx.out << base_json(res).dump() << "\n";
    } else {
      print_base_text(ctx.out, res, pairs);
    }
    return kExitOk;
  } catch (const CsvError& e) {
    ctx.err << "cellbench calib base: " << e.what() << "\n";
    return kExitDataError;
  } catch (const calib::CalibError& e) {
    ctx.err << "cellbench calib base: " << pairs_path << ": " << e.what() << "\n";
    return kExitDataError;
  }
}

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// Reads T_tracker_robot from the JSON `calib base --json` prints ({"R": 3x3, "t": 3}), or from the
/// "base" member of `calib joint --json`. Throws CsvError (a data error) with the reason.
Eigen::Isometry3d read_base_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CsvError(path + ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw CsvError(path + ": not valid JSON: " + e.what());
  }
  const nlohmann::json& b = j.contains("base") ? j.at("base") : j;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  try {
    const auto& R = b.at("R");
    const auto& t = b.at("t");
    if (!R.is_array() || R.size() != 3 || !t.is_array() || t.size() != 3) {
      throw CsvError(path + ": 'R' must be 3x3 and 't' a 3-vector");
    }
    Eigen::Matrix3d M;
    for (int r = 0; r < 3; ++r) {
      const auto& row = R.at(static_cast<std::size_t>(r));
      if (!row.is_array() || row.size() != 3) throw CsvError(path + ": 'R' must be 3x3");
      for (int c = 0; c < 3; ++c) M(r, c) = row.at(static_cast<std::size_t>(c)).get<double>();
      T.translation()(r) = t.at(static_cast<std::size_t>(r)).get<double>();
    }
    if (!M.allFinite() || !T.translation().allFinite() ||
        (M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
        M.determinant() < 0.0) {
      throw CsvError(path + ": 'R' is not a rotation matrix");
    }
    T.linear() = Eigen::Quaterniond(M).normalized().toRotationMatrix();
  } catch (const nlohmann::json::exception& e) {
    throw CsvError(path +
                   ": expected {\"R\": [[3x3]], \"t\": [x,y,z]} (the output of 'calib base "
                   "--json'): " +
                   e.what());
  }
  return T;
}

void print_residuals_text(std::ostringstream& s, const std::vector<double>& residuals,
                          const std::vector<std::size_t>& lines) {
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    s << "  pose " << std::setw(3) << i + 1 << " (line " << lines[i]
      << "): " << std::setprecision(4) << residuals[i] << " mm\n";
  }
}

int run_calib_tool(CommandContext& ctx, const std::string& poses_path, const std::string& base_path,
                   bool json) {
  try {
    const Eigen::Isometry3d T = read_base_json(base_path);
    const PoseTable poses = read_pose_table(poses_path);
    const calib::ToolCalibrationResult res =
        poses.q_tracker_target.empty()
            ? calib::calibrate_tool(poses.T_robot_flange, poses.p_tracker_mm, T)
            : calib::calibrate_tool_6dof(poses.T_robot_flange, poses.p_tracker_mm,
                                         poses.q_tracker_target, T);
    if (json) {
      nlohmann::json j{{"t_flange_tool", vec_json(res.p_flange_tool_mm)},
                       {"R_flange_tool", nullptr},
                       {"n", poses.lines.size()},
                       {"rms_mm", res.rms_mm},
                       {"max_mm", res.max_mm},
                       {"sigma_mm", res.sigma_mm},
                       {"std_t_flange_tool_mm", vec_json(res.std_p_flange_tool_mm)},
                       {"residuals_mm", res.residuals_mm}};
      if (res.R_flange_tool) {
        j["R_flange_tool"] = matrix_json(*res.R_flange_tool);
        j["abc_flange_tool_deg"] = vec_json(calib::kuka_abc_deg_from_rotation(*res.R_flange_tool));
        j["rotation_residuals_deg"] = res.rotation_residuals_deg;
      }
      ctx.out << j.dump() << "\n";
      return kExitOk;
    }
    std::ostringstream s;
    s << std::fixed << "Tool calibration with known base, " << poses.lines.size() << " poses"
      << (res.R_flange_tool ? " (6-DoF target)" : "") << "\n";
    s << std::setprecision(4) << "t_flange_tool (mm): " << res.p_flange_tool_mm.x() << " "
      << res.p_flange_tool_mm.y() << " " << res.p_flange_tool_mm.z() << "  (1 sigma "
      << res.std_p_flange_tool_mm.x() << " per axis)\n";
    if (res.R_flange_tool) {
      const Eigen::Vector3d abc = calib::kuka_abc_deg_from_rotation(*res.R_flange_tool);
      s << "R_flange_tool as KUKA A B C (deg): " << abc.x() << " " << abc.y() << " " << abc.z()
        << "\n";
    }
    s << "residuals: rms " << res.rms_mm << " mm, max " << res.max_mm << " mm\n";
    print_residuals_text(s, res.residuals_mm, poses.lines);
    ctx.out << s.str();
    return kExitOk;
  } catch (const CsvError& e) {
    ctx.err << "cellbench calib tool: " << e.what() << "\n";
    return kExitDataError;
  } catch (const calib::CalibError& e) {
    ctx.err << "cellbench calib tool: " << poses_path << ": " << e.what() << "\n";
    return kExitDataError;
  }
}

int run_calib_joint(CommandContext& ctx, const std::string& poses_path, bool json) {
  try {
    const PoseTable poses = read_pose_table(poses_path);
    const calib::JointCalibrationResult res =
        calib::calibrate_joint(poses.T_robot_flange, poses.p_tracker_mm, poses.weights);
    const double deg = 180.0 / std::numbers::pi;
    const Eigen::Vector3d t = res.T_tracker_robot.translation();
    const Eigen::Quaterniond& q = res.q_tracker_robot;
    if (json) {
      nlohmann::json j{{"base",
                        {{"R", matrix_json(res.T_tracker_robot.linear())},
                         {"t", vec_json(t)},
                         {"quaternion", {q.w(), q.x(), q.y(), q.z()}}}},
                       {"t_flange_tool", vec_json(res.p_flange_tool_mm)},
                       {"std",
                        {{"rotation_deg", vec_json(res.std_rotation_rad * deg)},
                         {"t_mm", vec_json(res.std_translation_mm)},
                         {"t_flange_tool_mm", vec_json(res.std_p_flange_tool_mm)}}},
                       {"n", poses.lines.size()},
                       {"sigma_mm", res.sigma_mm},
                       {"rms_mm", res.rms_mm},
                       {"max_mm", res.max_mm},
                       {"residuals_mm", res.residuals_mm},
                       {"relative_singular_value", res.relative_singular_value},
                       {"iterations", res.iterations}};
      ctx.out << j.dump() << "\n";
      return kExitOk;
    }
    std::ostringstream s;
    s << std::fixed << "Joint base + tool calibration (Levenberg-Marquardt), " << poses.lines.size()
      << " poses, " << res.iterations << " iterations\n";
    s << "T_tracker_robot (p_tracker = R * p_robot + t, mm):\n";
    const Eigen::Matrix3d R = res.T_tracker_robot.linear();
    for (int r = 0; r < 3; ++r) {
      s << "  [" << std::setprecision(6);
      for (int c = 0; c < 3; ++c) s << std::setw(10) << R(r, c);
      s << "  " << std::setprecision(4) << std::setw(12) << t(r) << " ]\n";
    }
    s << std::setprecision(4) << "1 sigma: rotation " << res.std_rotation_rad.x() * deg << " "
      << res.std_rotation_rad.y() * deg << " " << res.std_rotation_rad.z() * deg
      << " deg, translation " << res.std_translation_mm.x() << " " << res.std_translation_mm.y()
      << " " << res.std_translation_mm.z() << " mm\n";
    s << "t_flange_tool (mm): " << res.p_flange_tool_mm.x() << " " << res.p_flange_tool_mm.y()
      << " " << res.p_flange_tool_mm.z() << "  (1 sigma " << res.std_p_flange_tool_mm.x() << " "
      << res.std_p_flange_tool_mm.y() << " " << res.std_p_flange_tool_mm.z() << ")\n";
    s << "residuals: rms " << res.rms_mm << " mm, max " << res.max_mm << " mm, noise estimate "
      << res.sigma_mm << " mm/axis\n";
    print_residuals_text(s, res.residuals_mm, poses.lines);
    s << std::setprecision(3) << std::scientific << "conditioning sigma_min/sigma_max "
      << res.relative_singular_value << "\n";
    ctx.out << s.str();
    return kExitOk;
  } catch (const CsvError& e) {
    ctx.err << "cellbench calib joint: " << e.what() << "\n";
    return kExitDataError;
  } catch (const calib::CalibError& e) {
    ctx.err << "cellbench calib joint: " << poses_path << ": " << e.what() << "\n";
    return kExitDataError;
  }
}

}  // namespace

void add_calib_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* calib =
      app.add_subcommand("calib", "Calibrate the robot base and the tool against the tracker");
  calib->require_subcommand(1);

  CLI::App* base = calib->add_subcommand(
      "base", "Register the robot base frame to the tracker frame from point pairs (Horn)");
  auto pairs_path = std::make_shared<std::string>();
  auto base_opt = std::make_shared<BaseOptions>();
  base->add_option("--pairs", *pairs_path,
                   "CSV with robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z[,weight] (mm)")
      ->required()
      ->check(CLI::ExistingFile);
  base->add_flag("--json", base_opt->json, "Print one JSON object instead of the text report");
  base->add_flag(
      "--robust", base_opt->robust,
      "Reject gross outliers (least-median-of-squares start, IRLS, 4-sigma cut) and list "
      "the rejected rows");
  base->add_option("--loss", base_opt->loss, "M-estimator for --robust: tukey (default) or huber")
      ->check(CLI::IsMember({"tukey", "huber"}));
  base->callback([&ctx, pairs_path, base_opt] {
    ctx.action = [&ctx, pairs_path, base_opt] {
      return run_calib_base(ctx, *pairs_path, *base_opt);
    };
  });

  const std::string pose_columns =
      "CSV with x,y,z (mm), a,b,c (KUKA deg), tracker_x,tracker_y,tracker_z (mm) "
      "[,tracker_qw,tracker_qx,tracker_qy,tracker_qz] [,weight]";

  CLI::App* tool = calib->add_subcommand(
      "tool", "Calibrate the tool offset (and rotation, with a 6-DoF target) with a known base");
  auto tool_poses = std::make_shared<std::string>();
  auto tool_base = std::make_shared<std::string>();
  auto tool_json = std::make_shared<bool>(false);
  tool->add_option("--poses", *tool_poses, pose_columns)->required()->check(CLI::ExistingFile);
  tool->add_option("--base", *tool_base, "BASE.json as printed by 'cellbench calib base --json'")
      ->required()
      ->check(CLI::ExistingFile);
  tool->add_flag("--json", *tool_json, "Print one JSON object instead of the text report");
  tool->callback([&ctx, tool_poses, tool_base, tool_json] {
    ctx.action = [&ctx, tool_poses, tool_base, tool_json] {
      return run_calib_tool(ctx, *tool_poses, *tool_base, *tool_json);
    };
  });

  CLI::App* joint = calib->add_subcommand(
      "joint", "Solve the base registration and the tool offset together (single LED)");
  auto joint_poses = std::make_shared<std::string>();
  auto joint_json = std::make_shared<bool>(false);
  joint->add_option("--poses", *joint_poses, pose_columns)->required()->check(CLI::ExistingFile);
  joint->add_flag("--json", *joint_json, "Print one JSON object instead of the text report");
  joint->callback([&ctx, joint_poses, joint_json] {
    ctx.action = [&ctx, joint_poses, joint_json] {
      return run_calib_joint(ctx, *joint_poses, *joint_json);
    };
  });
}

}  // namespace cellbench::cli
