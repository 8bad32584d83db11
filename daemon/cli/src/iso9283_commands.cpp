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

constexpr const char* kAbcConvention = "KUKA A,B,C in deg: R = Rz(A) Ry(B) Rx(C)";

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

json pose_json(const iso::PoseStatistics& s) {
  json j = {{"pose", s.pose},
            {"n", s.n},
            {"command", arr(s.p_cmd_mm)},
            {"barycentre", arr(s.barycentre_mm)},
            {"AP_p", s.AP_p},
            {"AP_x", s.AP_xyz.x()},
            {"AP_y", s.AP_xyz.y()},
            {"AP_z", s.AP_xyz.z()},
            {"RP_l", s.RP_l},
            {"l_mean", s.l_mean_mm},
            {"S_l", s.S_l_mm}};
  if (!s.direction.empty()) j["direction"] = s.direction;
  if (s.has_orientation) {
    j["AP_a"] = s.AP_abc_deg.x();
    j["AP_b"] = s.AP_abc_deg.y();
    j["AP_c"] = s.AP_abc_deg.z();
    j["RP_a"] = s.RP_abc_deg.x();
    j["RP_b"] = s.RP_abc_deg.y();
    j["RP_c"] = s.RP_abc_deg.z();
  }
  return j;
}

json pose_conventions(const PoseArgs& a, const iso::PoseOptions& o, bool has_orientation) {
  json c = {{"frame", "robot base (or a frame parallel to it)"},
            {"units", "mm, deg"},
            {"input_orientation", kAbcConvention},
            {"standard_deviation", "sample, n-1"},
            {"AP", "barycentre - command (per pose, per direction)"},
            {"RP_l", "l_mean + 3 S_l (a radius)"},
            {"vAP", "max distance between the barycentres of the approach directions"},
            {"AD_axes", "mean |x1 - x2| - |xc1 - xc2| (absolute per-axis differences)"},
            {"RD", "3 S_D (read as +/-)"},
            {"distance_pair", o.distance_from + "-" + o.distance_to},
            {"drift_cycles", a.drift_cycles},
            {"command_tolerance_mm", o.command_tolerance_mm}};
  if (has_orientation) {
    c["orientation_deviation"] = iso::describe(o.frame);
    c["RP_abc"] = "3 S of the deviations (read as +/-); no combined orientation RP";
  }
  return c;
}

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
      json j;
      j["poses"] = json::array();
      for (const auto& p : r.poses) j["poses"].push_back(pose_json(p));
      j["vAP"] = json::array();
      for (const auto& v : r.multi_directional) {
        json e = {{"pose", v.pose}, {"directions", v.directions}, {"vAP_p", v.vAP_p}};
        if (v.has_orientation) {
          e["vAP_a"] = v.vAP_abc_deg.x();
          e["vAP_b"] = v.vAP_abc_deg.y();
          e["vAP_c"] = v.vAP_abc_deg.z();
        }
        j["vAP"].push_back(e);
      }
      j["distance"] = json::array();
      for (const auto& d : r.distances) {
        json e = {{"from", d.from},
                  {"to", d.to},
                  {"n", d.n},
                  {"D_c", d.D_c_mm},
                  {"D_mean", d.D_mean_mm},
                  {"AD_p", d.AD_p},
                  {"AD_x", d.AD_xyz.x()},
                  {"AD_y", d.AD_xyz.y()},
                  {"AD_z", d.AD_xyz.z()},
                  {"RD_p", d.RD_p},
                  {"RD_x", d.RD_xyz.x()},
                  {"RD_y", d.RD_xyz.y()},
                  {"RD_z", d.RD_xyz.z()}};
        if (d.has_orientation) {
          e["AD_a"] = d.AD_abc_deg.x();
          e["AD_b"] = d.AD_abc_deg.y();
          e["AD_c"] = d.AD_abc_deg.z();
          e["RD_a"] = d.RD_abc_deg.x();
          e["RD_b"] = d.RD_abc_deg.y();
          e["RD_c"] = d.RD_abc_deg.z();
        }
        j["distance"].push_back(e);
      }
      j["drift"] = json::array();
      for (const auto& d : r.drift) {
        json e = {{"pose", d.pose}, {"dAP_p", d.dAP_p}, {"dRP_l", d.dRP_l}};
        if (d.has_orientation) {
          e["dAP_abc"] = arr(d.dAP_abc_deg);
          e["dRP_abc"] = arr(d.dRP_abc_deg);
        }
        j["drift"].push_back(e);
      }
      j["conventions"] = pose_conventions(a, o, ori);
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

const char* combination_name(iso::CycleCombination c) {
  return c == iso::CycleCombination::kMean ? "mean" : "max";
}

json path_conventions(const PathCommandFile& f, const iso::PathOptions& o) {
  return {
      {"frame", "robot base, mm"},
      {"association",
       "normal plane through each command point; first crossing in the direction of travel, "
       "interpolated "
       "linearly between the samples either side (orientation: slerp); not nearest point, not time "
       "alignment"},
      {"planes", o.planes},
      {"margin_fraction", o.margin_fraction},
      {"capture_radius_mm", o.association.capture_radius_mm},
      {"lookahead_planes", o.association.lookahead_planes},
      {"min_cycles_per_plane",
       o.min_cycles_per_plane == 0 ? std::string("all") : std::to_string(o.min_cycles_per_plane)},
      {"standard_deviation", "sample, n-1"},
      {"RT", "max over planes of l_mean + 3 S_l"},
      {"velocity", "chord over samples k-w..k+1+w around the crossing"},
      {"velocity_half_window", o.association.velocity_half_window},
      {"velocity_margin_fraction", o.velocity_margin_fraction},
      {"orientation_deviation", iso::describe(o.frame)},
      {"input_orientation", kAbcConvention},
      {"corner_window_mm", f.corner_options.window_mm == 0.0
                               ? json("half the shorter adjacent segment")
                               : json(f.corner_options.window_mm)},
      {"corner_combination", combination_name(f.corner_options.combination)},
      {"CO",
       "largest distance beyond the outgoing segment's line towards the outside of the corner"},
      {"weave_margin_fraction", f.weaving_options.margin_fraction},
      {"weave_hysteresis_fraction", f.weaving_options.hysteresis_fraction},
      {"weave_stroke", "amplitude (half the peak-to-peak width)"},
  };
}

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
      j["weaving"] = {{"S_c_mm", w.S_c_mm},       {"F_c_hz", w.F_c_hz}, {"S_mean_mm", w.S_mean_mm},
                      {"F_mean_hz", w.F_mean_hz}, {"WS_pct", w.WS_pct}, {"WF_pct", w.WF_pct}};
      j["weaving"]["cycles"] = json::array();
      for (const auto& c : w.cycles) {
        j["weaving"]["cycles"].push_back({{"cycle", c.cycle},
                                          {"half_waves", c.half_waves},
                                          {"stroke_mm", c.stroke_mm},
                                          {"frequency_hz", c.frequency_hz}});
      }
      s << "  weaving: stroke " << w.S_mean_mm << " mm (command " << w.S_c_mm << "), frequency "
        << w.F_mean_hz << " Hz (command " << w.F_c_hz << "): WS " << w.WS_pct << " %, WF "
        << w.WF_pct << " %\n";
    } else {
      const iso::PathReport r = iso::analyze_path(f.path, cycles, o);
      j["AT_p"] = r.AT_p;
      j["RT_p"] = r.RT_p;
      if (r.has_orientation) {
        j["AT_a"] = r.AT_abc_deg.x();
        j["AT_b"] = r.AT_abc_deg.y();
        j["AT_c"] = r.AT_abc_deg.z();
        j["RT_a"] = r.RT_abc_deg.x();
        j["RT_b"] = r.RT_abc_deg.y();
        j["RT_c"] = r.RT_abc_deg.z();
      }
      if (r.has_velocity) {
        j["v_mean_mm_s"] = r.v_mean_mm_s;
        j["AV_pct"] = r.AV_pct;
        j["RV_pct"] = r.RV_pct;
        j["FV_mm_s"] = r.FV_mm_s;
        j["velocity_planes"] = r.velocity_planes;
      }
      j["planes_used"] = r.planes_used;
      j["excluded_planes"] = json::array();
      j["planes"] = json::array();
      for (std::size_t i = 0; i < r.planes.size(); ++i) {
        const auto& p = r.planes[i];
        json e = {{"i", i + 1},
                  {"s_mm", p.plane.s_mm},
                  {"point", arr(p.plane.point_mm)},
                  {"n", p.n},
                  {"used", p.used},
                  {"barycentre", arr(p.barycentre_mm)},
                  {"AT_mm", p.AT_mm},
                  {"RT_mm", p.RT_mm},
                  {"v_mean_mm_s", p.v_mean_mm_s},
                  {"velocity_window", p.velocity_window}};
        if (r.has_orientation) {
          e["AT_abc"] = arr(p.AT_abc_deg);
          e["RT_abc"] = arr(p.RT_abc_deg);
        }
        j["planes"].push_back(e);
        if (!p.used) j["excluded_planes"].push_back(i + 1);
      }
      j["cycles"] = json::array();
      for (const auto& c : r.cycles) {
        j["cycles"].push_back({{"cycle", c.cycle},
                               {"samples", c.samples},
                               {"crossings", c.crossings},
                               {"missing", c.missing},
                               {"v_mean_mm_s", c.v_mean_mm_s}});
      }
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
        j["CR_mm"] = cr.CR_mm;
        j["CO_mm"] = cr.CO_mm;
        j["corners"] = json::array();
        for (const auto& c : cr.corners) {
          j["corners"].push_back({{"corner", c.corner.index + 1},
                                  {"point", arr(c.corner.point_mm)},
                                  {"CR_mm", c.CR},
                                  {"CO_mm", c.CO},
                                  {"CR_cycles", c.CR_mm},
                                  {"CO_cycles", c.CO_mm},
                                  {"cycles", c.cycles},
                                  {"missing", c.missing},
                                  {"window_mm", c.window_mm}});
          s << "  corner " << c.corner.index + 1 << " " << c.corner.point_mm.transpose() << ": CR "
            << c.CR << " mm, CO " << c.CO << " mm (" << c.cycles.size() << " cycles)\n";
        }
        s << "  CR " << cr.CR_mm << " mm, CO " << cr.CO_mm << " mm (max over corners)\n";
      }
    }
    j["conventions"] = path_conventions(f, o);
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
