#include "cellbench/cli/iso9283_commands.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/csv_table.hpp"
#include "cellbench/cli/iso9283_input.hpp"
#include "cellbench/daemon/iso9283_json.hpp"
#include "cellbench/iso9283/corner_characteristics.hpp"
#include "cellbench/iso9283/iso9283_error.hpp"
#include "cellbench/iso9283/orientation.hpp"
#include "cellbench/iso9283/path_characteristics.hpp"
#include "cellbench/iso9283/pose_characteristics.hpp"
#include "cellbench/iso9283/test_cube.hpp"
#include "cellbench/iso9283/weaving_characteristics.hpp"

namespace cellbench::cli {
namespace {

using nlohmann::json;
namespace iso = cellbench::iso9283;

constexpr const char* kAbcConvention = daemon::kIsoAbcConvention;

json arr(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// "X,Y,Z" -> three finite numbers. Hand-written (three fields, from_chars) so that negative
// values and the error message are under our control; CLI11 would split on ',' but not name the
// option in its error.
bool parse_triple(const std::string& s, Eigen::Vector3d& out) {
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = s.find(',', start);
    if ((i < 2) == (comma == std::string::npos)) return false;
    const std::string f =
        s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const char* b = f.data();
    const char* e = f.data() + f.size();
    if (b != e && *b == '+') ++b;
    double v = 0.0;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (f.empty() || ec != std::errc() || p != e || !std::isfinite(v)) return false;
    out(i) = v;
    start = comma + 1;
  }
  return true;
}

std::string triple_check(const std::string& s) {
  Eigen::Vector3d v;
  return parse_triple(s, v) ? std::string() : "expected three numbers X,Y,Z, got '" + s + "'";
}

// ---------------------------------------------------------------- cube

struct CubeArgs {
  std::string center;
  double side = 0.0;
  int plane = 1;
  double fraction = 0.1;
  std::string orientation = "0,0,0";
  bool json = false;
};

int run_cube(CommandContext& ctx, const CubeArgs& a) {
  Eigen::Vector3d c;
  Eigen::Vector3d abc;
  parse_triple(a.center, c);
  parse_triple(a.orientation, abc);
  try {
    const iso::TestCube cube(c, a.side, iso::rotation_from_kuka_abc_deg(abc));
    const iso::CubePoses poses = cube.poses(a.plane, a.fraction);
    if (a.json) {
      json j;
      for (int k = 1; k <= 8; ++k) j["cube"]["C" + std::to_string(k)] = arr(cube.vertex(k));
      j["plane"] = poses.plane.name;
      j["plane_normal"] = arr(poses.plane.normal);
      j["poses"] = json::array();
      for (int k = 1; k <= 5; ++k)
        j["poses"].push_back({{"name", "P" + std::to_string(k)}, {"xyz", arr(poses.pose(k))}});
      j["conventions"] = {
          {"frame", "robot base, mm"},
          {"cube_orientation_abc_deg", arr(abc)},
          {"orientation_convention", kAbcConvention},
          {"labelling", "C1..C4 lower face in cyclic order, C5..C8 above C1..C4 (cube axes)"},
          {"fraction", a.fraction},
          {"pose_assignment",
           "P2, P3, P4, P5 at the plane corners in listed order; P2/P4 and P3/P5 share diagonals"},
      };
      ctx.out << j.dump() << "\n";
    } else {
      std::ostringstream s;
      s << std::fixed << std::setprecision(3);
      s << "ISO 9283 test cube, side " << a.side << " mm, centre " << c.transpose()
        << " (robot base, mm)\n";
      for (int k = 1; k <= 8; ++k) s << "  C" << k << "  " << cube.vertex(k).transpose() << "\n";
      s << "test plane " << poses.plane.name << ", normal " << poses.plane.normal.transpose()
        << "\n";
      s << "poses (fraction " << a.fraction << " of the diagonal from the corners):\n";
      for (int k = 1; k <= 5; ++k) s << "  P" << k << "  " << poses.pose(k).transpose() << "\n";
      ctx.out << s.str();
    }
    return kExitOk;
  } catch (const iso::Iso9283Error& e) {
    ctx.err << "cellbench iso9283 cube: " << e.what() << "\n";
    return kExitUsage;
  }
}

// ---------------------------------------------------------------- pose

struct PoseArgs {
  std::string input;
  bool json = false;
  std::string frame = "base";
  std::string distance = "P2,P4";
  std::size_t drift_cycles = 0;
};

int run_pose(CommandContext& ctx, const PoseArgs& a) {
  iso::PoseOptions o;
  o.frame = a.frame == "tool" ? iso::OrientationFrame::kTool : iso::OrientationFrame::kBase;
  const auto comma = a.distance.find(',');
  o.distance_from = a.distance.substr(0, comma);
  o.distance_to = a.distance.substr(comma + 1);
  o.drift_cycles = a.drift_cycles;
  try {
    const auto ms = read_pose_csv(a.input);
    const iso::PoseReport r = iso::analyze_poses(ms, o);
    const bool ori = ms.front().has_orientation;
    if (a.json) {
      const json j = daemon::iso_pose_report_json(r, o, ori);
      ctx.out << j.dump() << "\n";
      return kExitOk;
    }
    std::ostringstream s;
    s << std::fixed << std::setprecision(4);
    s << "ISO 9283 pose characteristics (" << a.input << ")\n";
    for (const auto& p : r.poses) {
      s << "  " << p.pose << (p.direction.empty() ? "" : " [" + p.direction + "]") << "  n=" << p.n
        << "  AP_p " << p.AP_p << " mm (x " << p.AP_xyz.x() << ", y " << p.AP_xyz.y() << ", z "
        << p.AP_xyz.z() << ")  RP_l " << p.RP_l << " mm\n";
      if (p.has_orientation) {
        s << "        AP_a,b,c " << p.AP_abc_deg.transpose() << " deg  RP_a,b,c +/-"
          << p.RP_abc_deg.transpose() << " deg\n";
      }
    }
    for (const auto& v : r.multi_directional) s << "  vAP " << v.pose << ": " << v.vAP_p << " mm\n";
    for (const auto& d : r.distances) {
      s << "  distance " << d.from << "-" << d.to << " (n=" << d.n << "): D_c " << d.D_c_mm
        << " mm, AD_p " << d.AD_p << " mm, RD_p +/-" << d.RD_p << " mm\n";
    }
    for (const auto& d : r.drift)
      s << "  drift " << d.pose << ": dAP_p " << d.dAP_p << " mm, dRP_l " << d.dRP_l << " mm\n";
    s << "conventions: sample SD (n-1); RP_l = l_mean + 3 S_l; "
      << (ori ? iso::describe(o.frame) : "no orientation") << "; input " << kAbcConvention << "\n";
    ctx.out << s.str();
    return kExitOk;
  } catch (const CsvError& e) {
    ctx.err << "cellbench iso9283 pose: " << e.what() << "\n";
  } catch (const InputError& e) {
    ctx.err << "cellbench iso9283 pose: " << e.what() << "\n";
  } catch (const iso::Iso9283Error& e) {
    ctx.err << "cellbench iso9283 pose: " << a.input << ": " << e.what() << "\n";
  }
  return kExitDataError;
}

// ---------------------------------------------------------------- path

struct PathArgs {
  std::string command;
  std::string samples;
  bool json = false;
  std::size_t planes = 0;   // 0: from the file or the default
  double capture_mm = 0.0;  // 0: from the file or the default
  std::string frame = "base";
};

int run_path(CommandContext& ctx, const PathArgs& a) {
  try {
    PathCommandFile f = read_path_command_json(a.command);
    const auto cycles = read_path_samples_csv(a.samples);
    iso::PathOptions& o = f.path_options;
    if (a.planes) o.planes = a.planes;
    if (a.capture_mm > 0.0) o.association.capture_radius_mm = a.capture_mm;
    o.frame = a.frame == "tool" ? iso::OrientationFrame::kTool : iso::OrientationFrame::kBase;
    json j;
    j["command"] = {{"type", f.type},
                    {"length_mm", f.path.length_mm()},
                    {"velocity_mm_s", f.path.velocity_mm_s()},
                    {"cycles", cycles.size()}};
    std::ostringstream s;
    s << std::fixed << std::setprecision(4);
    s << "ISO 9283 path characteristics: " << f.type << " path, " << f.path.length_mm() << " mm at "
      << f.path.velocity_mm_s() << " mm/s, " << cycles.size() << " cycles\n";
    if (f.weave) {
      const iso::WeavingReport w =
          iso::analyze_weaving(f.from_mm, f.to_mm, *f.weave, cycles, f.weaving_options);
      j["weaving"] = daemon::iso_weaving_report_json(w);
      s << "  weaving: stroke " << w.S_mean_mm << " mm (command " << w.S_c_mm << "), frequency "
        << w.F_mean_hz << " Hz (command " << w.F_c_hz << "): WS " << w.WS_pct << " %, WF "
        << w.WF_pct << " %\n";
    } else {
      const iso::PathReport r = iso::analyze_path(f.path, cycles, o);
      j.update(daemon::iso_path_report_json(r));
      s << "  AT_p " << r.AT_p << " mm, RT_p " << r.RT_p << " mm over " << r.planes_used << " of "
        << r.planes.size() << " normal planes\n";
      if (r.has_orientation) {
        s << "  AT_a,b,c " << r.AT_abc_deg.transpose() << " deg, RT_a,b,c "
          << r.RT_abc_deg.transpose() << " deg\n";
      }
      if (r.has_velocity) {
        s << "  AV " << r.AV_pct << " %, RV +/-" << r.RV_pct << " %, FV " << r.FV_mm_s
          << " mm/s (mean " << r.v_mean_mm_s << " mm/s over " << r.velocity_planes << " planes)\n";
      }
      for (const auto& c : r.cycles) {
        if (c.missing) s << "  cycle " << c.cycle << ": " << c.missing << " planes not crossed\n";
      }
      if (r.planes_used < r.planes.size()) {
        ctx.err << "cellbench iso9283 path: warning: " << r.planes.size() - r.planes_used
                << " normal planes were not crossed by enough cycles and are excluded (listed in "
                   "the result)\n";
      }
      if (!f.path.corners().empty()) {
        const iso::CornerReport cr = iso::analyze_corners(f.path, cycles, f.corner_options);
        daemon::add_iso_corner_report_json(j, cr);
        for (const auto& c : cr.corners) {
          s << "  corner " << c.corner.index + 1 << " " << c.corner.point_mm.transpose() << ": CR "
            << c.CR << " mm, CO " << c.CO << " mm (" << c.cycles.size() << " cycles)\n";
        }
        s << "  CR " << cr.CR_mm << " mm, CO " << cr.CO_mm << " mm (max over corners)\n";
      }
    }
    j["conventions"] = daemon::iso_path_conventions_json(o, f.corner_options, f.weaving_options);
    if (a.json) {
      ctx.out << j.dump() << "\n";
    } else {
      s << "conventions: normal-plane crossing (interpolated), " << o.planes << " planes, capture "
        << o.association.capture_radius_mm << " mm, sample SD (n-1); " << iso::describe(o.frame)
        << "\n";
      ctx.out << s.str();
    }
    return kExitOk;
  } catch (const CsvError& e) {
    ctx.err << "cellbench iso9283 path: " << e.what() << "\n";
  } catch (const InputError& e) {
    ctx.err << "cellbench iso9283 path: " << e.what() << "\n";
  } catch (const iso::Iso9283Error& e) {
    ctx.err << "cellbench iso9283 path: " << a.samples << ": " << e.what() << "\n";
  }
  return kExitDataError;
}

}  // namespace

void add_iso9283_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* grp =
      app.add_subcommand("iso9283", "ISO 9283 test cube and offline analysis of recorded data");
  grp->require_subcommand(1);
  const auto triple = CLI::Validator(triple_check, "X,Y,Z");
  const auto frame_check = CLI::IsMember({"base", "tool"});

  auto cube_args = std::make_shared<CubeArgs>();
  CLI::App* cube = grp->add_subcommand(
      "cube", "Print the test cube C1..C8, the test plane and the poses P1..P5");
  cube->add_option("--center", cube_args->center, "Cube centre X,Y,Z in the robot base frame (mm)")
      ->required()
      ->check(triple);
  cube->add_option("--side", cube_args->side, "Cube side length (mm)")
      ->required()
      ->check(CLI::PositiveNumber);
  cube->add_option("--plane", cube_args->plane, "Diagonal plane 1..4 (1 = C1-C2-C7-C8)")
      ->check(CLI::Range(1, 4));
  cube->add_option("--fraction", cube_args->fraction,
                   "Distance of P2..P5 from the corners, fraction of the diagonal")
      ->check(CLI::Range(0.08, 0.12));
  cube->add_option("--orientation", cube_args->orientation,
                   "Cube orientation A,B,C (deg, KUKA); default 0,0,0")
      ->check(triple);
  cube->add_flag("--json", cube_args->json, "Print one JSON object");
  cube->callback(
      [&ctx, cube_args] { ctx.action = [&ctx, cube_args] { return run_cube(ctx, *cube_args); }; });

  auto pose_args = std::make_shared<PoseArgs>();
  CLI::App* pose = grp->add_subcommand("pose", "AP, RP, vAP, AD, RD (and drift) from pose data");
  pose->add_option("--input", pose_args->input, "Pose CSV (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  pose->add_flag("--json", pose_args->json, "Print one JSON object");
  pose->add_option("--frame", pose_args->frame, "Orientation deviations about base or tool axes")
      ->check(frame_check);
  pose->add_option("--distance", pose_args->distance, "Pose pair for AD/RD (default P2,P4)")
      ->check(CLI::Validator(
          [](const std::string& s) {
            const auto c = s.find(',');
            return c == std::string::npos || c == 0 || c + 1 == s.size() ||
                           s.find(',', c + 1) != std::string::npos
                       ? std::string("expected two pose names A,B")
                       : std::string();
          },
          "A,B"));
  pose->add_option("--drift-cycles", pose_args->drift_cycles,
                   "dAP/dRP between the first and last K cycles of each pose (0 = off)");
  pose->callback(
      [&ctx, pose_args] { ctx.action = [&ctx, pose_args] { return run_pose(ctx, *pose_args); }; });

  auto path_args = std::make_shared<PathArgs>();
  CLI::App* path =
      grp->add_subcommand("path", "AT, RT, AV, RV, FV, CR, CO (or WS/WF) from path samples");
  path->add_option("--command", path_args->command, "Command path JSON (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  path->add_option("--samples", path_args->samples, "Path samples CSV: cycle,t,x,y,z[,a,b,c]")
      ->required()
      ->check(CLI::ExistingFile);
  path->add_flag("--json", path_args->json, "Print one JSON object");
  path->add_option("--planes", path_args->planes, "Number of normal planes (overrides the file)")
      ->check(CLI::Range(1, 10000000));
  path->add_option("--capture", path_args->capture_mm,
                   "Capture radius of a crossing, mm (overrides the file)")
      ->check(CLI::PositiveNumber);
  path->add_option("--frame", path_args->frame, "Orientation deviations about base or tool axes")
      ->check(frame_check);
  path->callback(
      [&ctx, path_args] { ctx.action = [&ctx, path_args] { return run_path(ctx, *path_args); }; });
}

}  // namespace cellbench::cli
