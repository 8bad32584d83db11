#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/cli/input_error.hpp"
#include "cellbench/iso9283/command_path.hpp"
#include "cellbench/iso9283/corner_characteristics.hpp"
#include "cellbench/iso9283/path_characteristics.hpp"
#include "cellbench/iso9283/pose_characteristics.hpp"
#include "cellbench/iso9283/trajectory.hpp"
#include "cellbench/iso9283/weaving_characteristics.hpp"

namespace cellbench::cli {

/// A command path file (docs/formats.md): the path, its analysis settings and an optional weave.
struct PathCommandFile {
  std::string type;  ///< linear, circle, polyline, rectangle
  iso9283::CommandPath path{Eigen::Vector3d::Zero()};
  std::optional<iso9283::WeaveCommand> weave;         ///< linear paths only
  Eigen::Vector3d from_mm = Eigen::Vector3d::Zero();  ///< linear: the ends (for weaving)
  Eigen::Vector3d to_mm = Eigen::Vector3d::Zero();
  iso9283::PathOptions path_options;
  iso9283::CornerOptions corner_options;
  iso9283::WeavingOptions weaving_options;
};

/// Pose data CSV: pose,cycle,cmd_x,cmd_y,cmd_z,x,y,z [,cmd_a,cmd_b,cmd_c,a,b,c] [,direction], any
/// column order (mm, KUKA A,B,C deg). Throws CsvError (syntax) or InputError (content), both with
/// the line number.
[[nodiscard]] std::vector<iso9283::PoseMeasurement> read_pose_csv(const std::string& path);

/// Path samples CSV: cycle,t,x,y,z [,a,b,c]; one Trajectory per cycle in order of first
/// appearance; t must strictly increase within a cycle.
[[nodiscard]] std::vector<iso9283::Trajectory> read_path_samples_csv(const std::string& path);

/// Command path JSON (docs/formats.md).
[[nodiscard]] PathCommandFile read_path_command_json(const std::string& path);

}  // namespace cellbench::cli
