#include "cellbench/cli/calib_commands.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/point_registration.hpp"
#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/csv_table.hpp"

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

int run_calib_base(CommandContext& ctx, const std::string& pairs_path, bool json) {
  try {
    const PairTable pairs = read_pairs(pairs_path);
    const calib::RegistrationResult res =
        calib::register_points(pairs.p_robot_mm, pairs.p_tracker_mm, pairs.weights);
    if (json) {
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

}  // namespace

void add_calib_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* calib =
      app.add_subcommand("calib", "Calibrate the robot base and the tool against the tracker");
  calib->require_subcommand(1);

  CLI::App* base = calib->add_subcommand(
      "base", "Register the robot base frame to the tracker frame from point pairs (Horn)");
  auto pairs_path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  base->add_option("--pairs", *pairs_path,
                   "CSV with robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z[,weight] (mm)")
      ->required()
      ->check(CLI::ExistingFile);
  base->add_flag("--json", *json, "Print one JSON object instead of the text report");
  base->callback([&ctx, pairs_path, json] {
    ctx.action = [&ctx, pairs_path, json] { return run_calib_base(ctx, *pairs_path, *json); };
  });
}

}  // namespace cellbench::cli
