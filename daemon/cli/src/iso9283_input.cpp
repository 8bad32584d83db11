#include "cellbench/cli/iso9283_input.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "cellbench/cli/csv_table.hpp"
#include "cellbench/iso9283/iso9283_error.hpp"
#include "cellbench/iso9283/orientation.hpp"

namespace cellbench::cli {
namespace {

std::string at_line(const CsvTable& csv, std::size_t row) {
  return csv.source_name() + ":" + std::to_string(csv.line_of(row));
}

int integer(const CsvTable& csv, std::size_t row, std::size_t col) {
  const double v = csv.number(row, col);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw InputError(at_line(csv, row) + ": column '" + csv.header().at(col) + "': '" +
                     csv.text(row, col) + "' is not an integer");
  }
  return static_cast<int>(v);
}

Eigen::Vector3d vec3(const CsvTable& csv, std::size_t row, const std::size_t (&cols)[3]) {
  return {csv.number(row, cols[0]), csv.number(row, cols[1]), csv.number(row, cols[2])};
}

// Orientation columns are all present or all absent; returns how many of `names` exist.
std::vector<std::size_t> optional_columns(const CsvTable& csv,
                                          const std::vector<std::string>& names) {
  std::vector<std::size_t> cols;
  std::vector<std::string> missing;
  for (const auto& n : names) {
    if (auto c = csv.find_column(n)) {
      cols.push_back(*c);
    } else {
      missing.push_back(n);
    }
  }
  if (!cols.empty() && !missing.empty()) {
    throw InputError(csv.source_name() +
                     ": orientation columns must be all present or all absent; missing '" +
                     missing.front() + "'");
  }
  return cols;
}

}  // namespace

std::vector<iso9283::PoseMeasurement> read_pose_csv(const std::string& path) {
  const CsvTable csv = CsvTable::read_file(path);
  const std::size_t pose = csv.require_column("pose");
  const std::size_t cycle = csv.require_column("cycle");
  const std::size_t cmd[3] = {csv.require_column("cmd_x"), csv.require_column("cmd_y"),
                              csv.require_column("cmd_z")};
  const std::size_t att[3] = {csv.require_column("x"), csv.require_column("y"),
                              csv.require_column("z")};
  const auto ori = optional_columns(csv, {"cmd_a", "cmd_b", "cmd_c", "a", "b", "c"});
  const auto dir = csv.find_column("direction");
  std::vector<iso9283::PoseMeasurement> out;
  out.reserve(csv.row_count());
  for (std::size_t r = 0; r < csv.row_count(); ++r) {
    iso9283::PoseMeasurement m;
    m.pose = csv.text(r, pose);
    if (m.pose.empty()) throw InputError(at_line(csv, r) + ": column 'pose' is empty");
    m.cycle = integer(csv, r, cycle);
    if (dir) m.direction = csv.text(r, *dir);
    m.p_cmd_mm = vec3(csv, r, cmd);
    m.p_mm = vec3(csv, r, att);
    if (!ori.empty()) {
      m.has_orientation = true;
      m.R_cmd = iso9283::rotation_from_kuka_abc_deg(
          {csv.number(r, ori[0]), csv.number(r, ori[1]), csv.number(r, ori[2])});
      m.R = iso9283::rotation_from_kuka_abc_deg(
          {csv.number(r, ori[3]), csv.number(r, ori[4]), csv.number(r, ori[5])});
    }
    out.push_back(std::move(m));
  }
  if (out.empty()) throw InputError(path + ": no data rows");
  return out;
}

std::vector<iso9283::Trajectory> read_path_samples_csv(const std::string& path) {
  const CsvTable csv = CsvTable::read_file(path);
  const std::size_t cycle = csv.require_column("cycle");
  const std::size_t t = csv.require_column("t");
  const std::size_t pos[3] = {csv.require_column("x"), csv.require_column("y"),
                              csv.require_column("z")};
  const auto ori = optional_columns(csv, {"a", "b", "c"});
  // First pass: rows per cycle, checking time order with line numbers.
  std::vector<int> order;
  std::map<int, std::vector<std::size_t>> rows;
  std::map<int, std::pair<double, std::size_t>> last;  // cycle -> (t, row)
  for (std::size_t r = 0; r < csv.row_count(); ++r) {
    const int c = integer(csv, r, cycle);
    const double tr = csv.number(r, t);
    auto it = last.find(c);
    if (it != last.end() && !(tr > it->second.first)) {
      throw InputError(at_line(csv, r) + ": column 't': time " + csv.text(r, t) + " s of cycle " +
                       std::to_string(c) + " does not increase (previous sample on line " +
                       std::to_string(csv.line_of(it->second.second)) + ")");
    }
    if (it == last.end()) order.push_back(c);
    last[c] = {tr, r};
    rows[c].push_back(r);
  }
  if (order.empty()) throw InputError(path + ": no data rows");
  std::vector<iso9283::Trajectory> out;
  for (int c : order) {
    const auto& rs = rows[c];
    iso9283::Trajectory tr;
    tr.cycle = c;
    tr.t_s.reserve(rs.size());
    tr.p_mm.resize(3, static_cast<Eigen::Index>(rs.size()));
    if (!ori.empty()) tr.q_wxyz.resize(4, static_cast<Eigen::Index>(rs.size()));
    for (std::size_t k = 0; k < rs.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      tr.t_s.push_back(csv.number(rs[k], t));
      tr.p_mm.col(i) = vec3(csv, rs[k], pos);
      if (!ori.empty()) {
        const Eigen::Quaterniond q(iso9283::rotation_from_kuka_abc_deg(
            {csv.number(rs[k], ori[0]), csv.number(rs[k], ori[1]), csv.number(rs[k], ori[2])}));
        tr.q_wxyz.col(i) << q.w(), q.x(), q.y(), q.z();
      }
    }
    out.push_back(std::move(tr));
  }
  return out;
}

namespace {

using nlohmann::json;

struct JsonReader {
  std::string file;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file + ": '" + key + "' " + what);
  }
  const json& get(const json& obj, const std::string& key) const {
    if (!obj.contains(key)) fail(key, "is missing");
    return obj.at(key);
  }
  double number(const json& obj, const std::string& key) const {
    const json& v = get(obj, key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "must be a finite number");
    return v.get<double>();
  }
  double number_or(const json& obj, const std::string& key, double dflt) const {
    return obj.contains(key) ? number(obj, key) : dflt;
  }
  Eigen::Vector3d vec(const json& v, const std::string& key) const {
    if (!v.is_array() || v.size() != 3) fail(key, "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      const json& e = v.at(static_cast<std::size_t>(i));
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        fail(key, "must be an array of 3 numbers");
      out(i) = e.get<double>();
    }
    return out;
  }
  Eigen::Vector3d vec(const json& obj, const char* key) const {
    return vec(get(obj, key), std::string(key));
  }
  std::vector<Eigen::Vector3d> points(const json& obj, const std::string& key) const {
    const json& v = get(obj, key);
    if (!v.is_array()) fail(key, "must be an array of [x, y, z] points");
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(vec(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
  std::size_t count(const json& obj, const std::string& key, std::size_t dflt) const {
    if (!obj.contains(key)) return dflt;
    const double v = number(obj, key);
    if (v < 0 || v != std::floor(v) || v > 1e7) fail(key, "must be a non-negative integer");
    return static_cast<std::size_t>(v);
  }
};

}  // namespace

PathCommandFile read_path_command_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  const JsonReader rd{path};
  if (!doc.is_object()) throw InputError(path + ": the top level must be an object");
  const json& type = rd.get(doc, "type");
  if (!type.is_string()) rd.fail("type", "must be a string");
  PathCommandFile f;
  f.type = type.get<std::string>();
  try {
    if (f.type == "linear") {
      f.from_mm = rd.vec(doc, "from");
      f.to_mm = rd.vec(doc, "to");
      f.path = iso9283::CommandPath::line(f.from_mm, f.to_mm);
    } else if (f.type == "circle") {
      f.path =
          iso9283::CommandPath::circle(rd.vec(doc, "center"), rd.vec(doc, "normal"),
                                       rd.vec(doc, "start"), rd.number_or(doc, "sweep_deg", 360.0));
    } else if (f.type == "polyline") {
      const json& closed = doc.contains("closed") ? doc.at("closed") : json(false);
      if (!closed.is_boolean()) rd.fail("closed", "must be true or false");
      f.path = iso9283::CommandPath::polyline(rd.points(doc, "points"), closed.get<bool>());
    } else if (f.type == "rectangle") {
      f.path = iso9283::CommandPath::rectangle(rd.points(doc, "corners"));
    } else {
      rd.fail("type", "must be linear, circle, polyline or rectangle, got '" + f.type + "'");
    }
    f.path.set_velocity_mm_s(rd.number(doc, "velocity_mm_s"));
    if (doc.contains("orientation_abc_deg")) {
      const Eigen::Matrix3d R0 =
          iso9283::rotation_from_kuka_abc_deg(rd.vec(doc, "orientation_abc_deg"));
      const Eigen::Matrix3d R1 =
          doc.contains("orientation_end_abc_deg")
              ? iso9283::rotation_from_kuka_abc_deg(rd.vec(doc, "orientation_end_abc_deg"))
              : R0;
      f.path.set_orientation(R0, R1);
    } else if (doc.contains("orientation_end_abc_deg")) {
      rd.fail("orientation_end_abc_deg", "needs 'orientation_abc_deg' for the start");
    }
    if (doc.contains("weave")) {
      if (f.type != "linear") rd.fail("weave", "is only allowed on a linear path");
      const json& w = doc.at("weave");
      if (!w.is_object()) rd.fail("weave", "must be an object");
      f.weave = iso9283::WeaveCommand{rd.number(w, "amplitude_mm"), rd.number(w, "frequency_hz"),
                                      rd.vec(w, "direction")};
    }
    if (doc.contains("analysis")) {
      const json& a = doc.at("analysis");
      if (!a.is_object()) rd.fail("analysis", "must be an object");
      auto& po = f.path_options;
      po.planes = rd.count(a, "planes", po.planes);
      po.margin_fraction = rd.number_or(a, "margin_fraction", po.margin_fraction);
      po.association.capture_radius_mm =
          rd.number_or(a, "capture_radius_mm", po.association.capture_radius_mm);
      po.association.lookahead_planes =
          rd.count(a, "lookahead_planes", po.association.lookahead_planes);
      po.association.velocity_half_window =
          rd.count(a, "velocity_half_window", po.association.velocity_half_window);
      po.velocity_margin_fraction =
          rd.number_or(a, "velocity_margin_fraction", po.velocity_margin_fraction);
      po.min_cycles_per_plane = rd.count(a, "min_cycles_per_plane", po.min_cycles_per_plane);
      f.corner_options.window_mm = rd.number_or(a, "corner_window_mm", f.corner_options.window_mm);
      f.weaving_options.margin_fraction =
          rd.number_or(a, "weave_margin_fraction", f.weaving_options.margin_fraction);
      f.weaving_options.hysteresis_fraction =
          rd.number_or(a, "weave_hysteresis_fraction", f.weaving_options.hysteresis_fraction);
      if (a.contains("corner_combination")) {
        const json& c = a.at("corner_combination");
        if (c == "mean") {
          f.corner_options.combination = iso9283::CycleCombination::kMean;
        } else if (c == "max") {
          f.corner_options.combination = iso9283::CycleCombination::kMax;
        } else {
          rd.fail("corner_combination", "must be \"mean\" or \"max\"");
        }
      }
    }
  } catch (const iso9283::Iso9283Error& e) {
    throw InputError(path + ": " + e.what());
  }
  return f;
}

}  // namespace cellbench::cli
