#include "cellbench/cli/run_report.hpp"

#include <cmath>
#include <ctime>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace cellbench::cli {
namespace {

using nlohmann::json;

std::string utc(const json& us) {
  if (!us.is_number_integer()) return "-";
  const auto t = static_cast<std::time_t>(us.get<std::int64_t>() / 1'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%d %H:%M:%S UTC");
  return s.str();
}

/// A number for a person: integers as they are, others with 4 decimals, tiny ones in e-notation.
std::string num(const json& v) {
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (!v.is_number()) return v.is_null() ? "-" : v.dump();
  const double d = v.get<double>();
  std::ostringstream s;
  if (d != 0.0 && std::fabs(d) < 1e-3) {
    s << std::scientific << std::setprecision(3) << d;
  } else {
    s << std::fixed << std::setprecision(4) << d;
  }
  return s.str();
}

std::string scalar(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  return num(v);
}

bool is_scalar(const json& v) { return !v.is_object() && !v.is_array(); }

bool all_scalars(const json& a) {
  for (const auto& e : a) {
    if (!is_scalar(e)) return false;
  }
  return true;
}

std::string inline_array(const json& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < a.size(); ++i) s += (i == 0 ? "" : ", ") + scalar(a[i]);
  return s + "]";
}

/// Any JSON value as indented "key: value" lines.
void tree(std::ostream& out, const json& v, int indent) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (v.is_object()) {
    for (const auto& [key, value] : v.items()) {
      if (is_scalar(value)) {
        out << pad << key << ": " << scalar(value) << "\n";
      } else if (value.is_array() && all_scalars(value)) {
        out << pad << key << ": " << inline_array(value) << "\n";
      } else if (value.empty()) {
        out << pad << key << ": " << (value.is_array() ? "[]" : "{}") << "\n";
      } else {
        out << pad << key << ":\n";
        tree(out, value, indent + 2);
      }
    }
  } else if (v.is_array()) {
    for (const auto& e : v) {
      if (is_scalar(e)) {
        out << pad << "- " << scalar(e) << "\n";
      } else if (e.is_array() && all_scalars(e)) {
        out << pad << "- " << inline_array(e) << "\n";
      } else {
        out << pad << "-\n";
        tree(out, e, indent + 2);
      }
    }
  } else {
    out << pad << scalar(v) << "\n";
  }
}

/// A table with columns sized to their contents; the first column is left-aligned.
void table(std::ostream& out, const std::vector<std::string>& head,
           const std::vector<std::vector<std::string>>& rows, int indent) {
  std::vector<std::size_t> w(head.size());
  for (std::size_t c = 0; c < head.size(); ++c) w[c] = head[c].size();
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size() && c < w.size(); ++c) w[c] = std::max(w[c], r[c].size());
  }
  const auto line = [&](const std::vector<std::string>& r) {
    out << std::string(static_cast<std::size_t>(indent), ' ');
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (c == 0) {
        out << std::left << std::setw(static_cast<int>(w[c])) << r[c];
      } else {
        out << "  " << std::right << std::setw(static_cast<int>(w[c])) << r[c];
      }
    }
    out << std::left << "\n";
  };
  line(head);
  for (const auto& r : rows) line(r);
}

std::string get(const json& o, const char* key) {
  return o.is_object() && o.contains(key) ? scalar(o[key]) : std::string("-");
}

void pose_characteristics(std::ostream& out, const json& c) {
  bool orientation = false;
  bool directions = false;
  for (const auto& p : c["poses"]) {
    orientation = orientation || p.contains("AP_a");
    directions = directions || p.contains("direction");
  }
  out << "characteristics: ISO 9283 pose (mm"
      << (orientation ? ", deg"
                      : "; position characteristics only: the target measures no "
                        "orientation")
      << ")\n";
  std::vector<std::string> head{"POSE"};
  if (directions) head.emplace_back("DIR");
  for (const char* k : {"n", "AP_p", "AP_x", "AP_y", "AP_z", "RP_l"}) head.emplace_back(k);
  if (orientation) {
    for (const char* k : {"AP_a", "AP_b", "AP_c", "RP_a", "RP_b", "RP_c"}) head.emplace_back(k);
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : c["poses"]) {
    std::vector<std::string> r{get(p, "pose")};
    if (directions) r.push_back(p.contains("direction") ? get(p, "direction") : "");
    for (std::size_t k = directions ? 2 : 1; k < head.size(); ++k)
      r.push_back(get(p, head[k].c_str()));
    rows.push_back(std::move(r));
  }
  table(out, head, rows, 2);
  if (c.contains("vAP")) {
    for (const auto& v : c["vAP"]) {
      out << "  vAP " << get(v, "pose") << ": " << get(v, "vAP_p") << " mm";
      if (v.contains("directions") && v["directions"].is_array()) {
        out << " (directions " << inline_array(v["directions"]) << ")";
      }
      out << "\n";
    }
  }
  if (c.contains("distance")) {
    for (const auto& d : c["distance"]) {
      out << "  distance " << get(d, "from") << "-" << get(d, "to") << " (n=" << get(d, "n")
          << "): D_c " << get(d, "D_c") << " mm, AD_p " << get(d, "AD_p") << " mm, RD_p +/-"
          << get(d, "RD_p") << " mm\n";
    }
  }
  if (c.contains("drift")) {
    for (const auto& d : c["drift"]) {
      out << "  drift " << get(d, "pose") << ": dAP_p " << get(d, "dAP_p") << " mm, dRP_l "
          << get(d, "dRP_l") << " mm\n";
    }
  }
}

void path_characteristics(std::ostream& out, const json& c) {
  out << "characteristics: ISO 9283 path";
  if (c.contains("command") && c["command"].is_object()) {
    const json& k = c["command"];
    out << " (" << get(k, "type") << ", " << get(k, "length_mm") << " mm at "
        << get(k, "velocity_mm_s") << " mm/s, " << get(k, "cycles") << " cycles)";
  }
  out << "\n";
  if (c.contains("AT_p")) {
    out << "  AT_p " << get(c, "AT_p") << " mm, RT_p " << get(c, "RT_p") << " mm";
    if (c.contains("planes_used")) {
      out << " over " << get(c, "planes_used") << " of "
          << (c.contains("planes") ? std::to_string(c["planes"].size()) : std::string("?"))
          << " normal planes";
    }
    out << "\n";
  }
  if (c.contains("AT_a")) {
    out << "  AT_a,b,c " << get(c, "AT_a") << " " << get(c, "AT_b") << " " << get(c, "AT_c")
        << " deg, RT_a,b,c " << get(c, "RT_a") << " " << get(c, "RT_b") << " " << get(c, "RT_c")
        << " deg\n";
  } else if (c.contains("AT_p")) {
    out << "  position characteristics only (the target measures no orientation)\n";
  }
  if (c.contains("AV_pct")) {
    out << "  AV " << get(c, "AV_pct") << " %, RV +/-" << get(c, "RV_pct") << " %, FV "
        << get(c, "FV_mm_s") << " mm/s (mean " << get(c, "v_mean_mm_s") << " mm/s over "
        << get(c, "velocity_planes") << " planes)\n";
  }
  if (c.contains("cycles")) {
    for (const auto& k : c["cycles"]) {
      if (k.value("missing", 0) > 0) {
        out << "  cycle " << get(k, "cycle") << ": " << get(k, "missing")
            << " planes not crossed\n";
      }
    }
  }
  if (c.contains("corners")) {
    for (const auto& k : c["corners"]) {
      out << "  corner " << get(k, "corner") << " "
          << (k.contains("point") ? inline_array(k["point"]) : std::string()) << ": CR "
          << get(k, "CR_mm") << " mm, CO " << get(k, "CO_mm") << " mm\n";
    }
    out << "  CR " << get(c, "CR_mm") << " mm, CO " << get(c, "CO_mm")
        << " mm (max over corners)\n";
  }
  if (c.contains("weaving")) {
    const json& w = c["weaving"];
    out << "  weaving: stroke " << get(w, "S_mean_mm") << " mm (command " << get(w, "S_c_mm")
        << "), frequency " << get(w, "F_mean_hz") << " Hz (command " << get(w, "F_c_hz") << "): WS "
        << get(w, "WS_pct") << " %, WF " << get(w, "WF_pct") << " %\n";
  }
}

void characteristics(std::ostream& out, const json& c) {
  if (c.is_object() && c.contains("poses") && c["poses"].is_array()) {
    pose_characteristics(out, c);
  } else if (c.is_object() && (c.contains("AT_p") || c.contains("weaving"))) {
    path_characteristics(out, c);
  } else {
    out << "characteristics:\n";
    tree(out, c, 2);
    return;
  }
  if (c.contains("conventions") && c["conventions"].is_object()) {
    out << "  conventions:\n";
    tree(out, c["conventions"], 4);
  }
}

void alarms(std::ostream& out, const json& a) {
  if (!a.is_array()) {
    out << "alarms:\n";
    tree(out, a, 2);
    return;
  }
  out << "alarms: " << (a.empty() ? "none" : std::to_string(a.size())) << "\n";
  for (const auto& e : a) {
    if (!e.is_object()) {
      out << "  - " << scalar(e) << "\n";
      continue;
    }
    std::string line;
    for (const auto& [k, v] : e.items()) {
      line += (line.empty() ? "" : ", ") + k + " " + (is_scalar(v) ? scalar(v) : v.dump());
    }
    out << "  - " << line << "\n";
  }
}

}  // namespace

void print_run_report(std::ostream& out, const json& run) {
  out << "run #" << run.value("id", 0) << " " << run.value("kind", "") << ": "
      << run.value("state", "") << "\n";
  out << "  created " << utc(run.value("created_at_us", json())) << ", ended "
      << utc(run.value("ended_at_us", json())) << "\n";
  if (!run.value("note", "").empty()) out << "  note: " << run.value("note", "") << "\n";
  if (run.contains("params") && !run["params"].empty()) {
    out << "  params: " << run["params"].dump() << "\n";
  }
  const json cal = run.value("calibration", json());
  if (cal.is_object()) {
    // A calibration run records the calibration it produced; any other run the one it used.
    const bool produced = run.value("kind", "").rfind("calibrate", 0) == 0;
    out << "  calibration " << (produced ? "produced" : "used") << ": #" << cal.value("id", 0)
        << " (" << cal.value("kind", "") << ", " << utc(cal.value("created_at_us", json()))
        << ")\n";
  }
  if (run.contains("samples") && run["samples"].is_object()) {
    const json& s = run["samples"];
    out << "  samples: " << get(s, "robot") << " robot, " << get(s, "tracker") << " tracker, "
        << get(s, "attained_poses") << " attained poses\n";
  }
  const json results = run.value("results", json::object());
  if (results.empty()) {
    out << "no results stored\n";
    return;
  }
  const auto section = [&](const char* name, const auto& render) {
    if (results.contains(name)) {
      out << "\n";
      render(results[name]);
    }
  };
  section("summary", [&](const json& v) {
    out << "summary:\n";
    tree(out, v, 2);
  });
  section("characteristics", [&](const json& v) { characteristics(out, v); });
  section("calibration", [&](const json& v) {
    out << "calibration:\n";
    tree(out, v, 2);
  });
  section("validation", [&](const json& v) {
    out << "validation:\n";
    tree(out, v, 2);
  });
  section("alarms", [&](const json& v) { alarms(out, v); });
  section("path_metrics", [&](const json& v) {
    out << "path_metrics:\n";
    tree(out, v, 2);
  });
  for (const auto& [name, value] : results.items()) {
    if (name == "summary" || name == "characteristics" || name == "calibration" ||
        name == "validation" || name == "alarms" || name == "path_metrics") {
      continue;
    }
    out << "\n" << name << ":\n";
    std::istringstream lines(value.dump(2));
    for (std::string l; std::getline(lines, l);) out << "  " << l << "\n";
  }
}

}  // namespace cellbench::cli
