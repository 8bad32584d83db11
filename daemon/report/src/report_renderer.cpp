#include "cellbench/report/report_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <set>
#include <sstream>

#include "cellbench/report/html_text.hpp"
#include "cellbench/report/svg_plot.hpp"

namespace cellbench::report {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 57.29577951308232;

const char* const kCss = R"css(
body{font-family:"DejaVu Sans",Arial,Helvetica,sans-serif;margin:24px auto;max-width:1180px;
color:#222;font-size:14px;line-height:1.4;padding:0 16px}
h1{font-size:22px;margin-bottom:4px}h2{font-size:17px;border-bottom:2px solid #345;
padding-bottom:3px;margin-top:28px}h3{font-size:14px;margin:16px 0 6px}
table{border-collapse:collapse;margin:6px 0 10px}th,td{border:1px solid #ccc;padding:3px 7px;
text-align:left;vertical-align:top}th{background:#eef2f6}td.num{text-align:right;
font-variant-numeric:tabular-nums;white-space:nowrap}tr.warn td{background:#fff4e0}
.sub{color:#555}.small{font-size:12px;color:#555}.ok{color:#1a7f37}.bad{color:#b42318}
.grid{display:flex;flex-wrap:wrap;gap:10px}.fig{border:1px solid #ddd;padding:4px;
background:#fafafa}.fig p{margin:2px 4px;font-size:12px;color:#444}
code{background:#f3f3f3;padding:0 3px}svg.plot{display:block}
@media print{body{margin:0}h2{break-after:avoid}.fig{break-inside:avoid}}
)css";

std::string esc(const std::string& s) { return html_escape(s); }

std::string str(const json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number()) return readable(v.get<double>());
  if (v.is_array()) {
    bool scalars = true;
    for (const auto& e : v) scalars = scalars && !e.is_structured();
    if (scalars) {
      std::string s = "[";
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + str(v[i]);
      return s + "]";
    }
  }
  return v.dump();
}

/// The value at a "/"-separated path, or null.
json at(const json& j, const std::string& path) {
  const json* cur = &j;
  std::size_t start = 0;
  while (start <= path.size()) {
    const auto slash = path.find('/', start);
    const std::string key =
        path.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (!cur->is_object() || !cur->contains(key)) return json();
    cur = &(*cur)[key];
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return *cur;
}

double num(const json& j, const std::string& path) {
  const json v = at(j, path);
  return v.is_number() ? v.get<double>() : kNaN;
}

std::string utc(const json& us) {
  if (!us.is_number_integer()) return "-";
  const auto t = static_cast<std::time_t>(us.get<std::int64_t>() / 1'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string vec_mm(const std::array<double, 3>& v, int dec = 3) {
  return "(" + fixed(v[0], dec) + ", " + fixed(v[1], dec) + ", " + fixed(v[2], dec) + ")";
}

/// A two-column table of (label, value) pairs; values already HTML.
class KvTable {
 public:
  void row(const std::string& key, const std::string& value_html) {
    rows_.emplace_back(key, value_html);
  }
  void text(const std::string& key, const std::string& value) { row(key, esc(value)); }
  void json_value(const std::string& key, const json& v) {
    if (!v.is_null()) text(key, str(v));
  }
  [[nodiscard]] std::string html() const {
    if (rows_.empty()) return "<p class=\"sub\">not recorded</p>";
    std::string s = "<table class=\"kv\">";
    for (const auto& [k, v] : rows_) s += "<tr><th>" + esc(k) + "</th><td>" + v + "</td></tr>";
    return s + "</table>";
  }

 private:
  std::vector<std::pair<std::string, std::string>> rows_;
};

std::string section(const std::string& id, const std::string& title, const std::string& body) {
  return "<section id=\"" + esc(id) + "\"><h2>" + esc(title) + "</h2>" + body + "</section>\n";
}

std::string para(const std::string& text) { return "<p>" + esc(text) + "</p>"; }
std::string small(const std::string& text) { return "<p class=\"small\">" + esc(text) + "</p>"; }

std::string figure(const std::string& svg, const std::string& caption) {
  return "<div class=\"fig\">" + svg + "<p>" + esc(caption) + "</p></div>";
}

std::string test_name(const json& run) {
  const std::string kind = run.value("kind", "");
  return kind.rfind("test.", 0) == 0 ? kind.substr(5) : kind;
}

}  // namespace

ReportRenderer::ReportRenderer(const ReportData& data)
    : d_(data),
      u_(data.uncertainty),
      rows_(characteristic_rows(data.results.value("characteristics", json()), u_)) {}

std::string ReportRenderer::characteristics_csv() const {
  return report::characteristics_csv(rows_);
}

nlohmann::json ReportRenderer::results_json() const {
  json passes = json::array();
  for (const auto& p : d_.path_passes) {
    passes.push_back({{"cycle", p.cycle},
                      {"planes_crossed", p.s_mm.size()},
                      {"planes_missing", p.missing},
                      {"max_deviation_mm", p.max_deviation_mm},
                      {"s_mm", p.s_mm},
                      {"deviation_mm", p.deviation_mm},
                      {"speed_mm_s", p.speed_mm_s}});
  }
  const auto opt = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  const UncertaintyInputs& in = u_.inputs();
  json cal = json();
  if (d_.calibration.is_object()) {
    const json r = d_.calibration.value("result", json::object());
    cal = {{"id", d_.calibration.value("id", json())},
           {"kind", d_.calibration.value("kind", json())},
           {"run_id", d_.calibration.value("run_id", json())},
           {"rms_mm", r.value("rms_mm", json())},
           {"tre_mm", r.value("tre_mm", json())},
           {"sigma_mm", r.value("sigma_mm", json())},
           {"max_mm", r.value("max_mm", json())},
           {"std_translation_mm", r.value("std_translation_mm", json())},
           {"std_rotation_rad", r.value("std_rotation_rad", json())},
           {"residuals", r.value("residuals", json())}};
  }
  return json{{"format", "cellbench report 1"},
              {"generated_utc", d_.generated_utc},
              {"generator", d_.generator},
              {"run",
               {{"id", d_.run.value("id", json())},
                {"kind", d_.run.value("kind", json())},
                {"state", d_.run.value("state", json())},
                {"params", d_.run.value("params", json())},
                {"created_at_us", d_.run.value("created_at_us", json())},
                {"ended_at_us", d_.run.value("ended_at_us", json())}}},
              {"characteristics", characteristics_json(rows_)},
              {"uncertainty",
               {{"coverage_factor", MeasurementUncertainty::kCoverage},
                {"frame_noise_mm", opt(in.frame_noise_mm)},
                {"frames_per_pose", opt(in.frames_per_pose)},
                {"registration_tre_mm", opt(in.registration_tre_mm)},
                {"rotation_std_deg", opt(in.rotation_std_deg)},
                {"instrument_mpe_mm", opt(in.instrument_mpe_mm)},
                {"frame_period_s", opt(in.frame_period_s)},
                {"u_pose_point_mm", opt(u_.pose_point_mm())},
                {"u_path_point_mm", opt(u_.path_point_mm())},
                {"u_registration_mm", opt(u_.registration_mm())},
                {"u_instrument_mm", opt(u_.instrument_mm())}}},
              {"calibration", cal},
              {"path_deviation", passes},
              {"notes", d_.notes},
              {"results", d_.results}};
}

std::string ReportRenderer::html() const {
  const json& run = d_.run;
  const json& res = d_.results;
  const json& cfg = d_.config;
  const json ch = res.value("characteristics", json());
  const json summary = res.value("summary", json());
  const std::string rid = run.contains("id") ? str(run["id"]) : "?";
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
    << "<title>" << esc("ISO 9283 test report, run #" + rid + " (" + run.value("kind", "") + ")")
    << "</title><style>" << kCss << "</style></head><body>\n";
  o << "<header><h1>" << esc("ISO 9283 test report: run #" + rid + ", " + run.value("kind", ""))
    << "</h1><p class=\"sub\">"
    << esc(str(at(ch, "program/name")) != "-" ? str(at(ch, "program/name")) : test_name(run))
    << (at(ch, "program/clause").is_string()
            ? esc(" (ISO 9283 " + at(ch, "program/clause").get<std::string>() + ")")
            : "")
    << ". Generated " << esc(d_.generated_utc) << " by " << esc(d_.generator) << ".</p></header>\n";

  // ------------------------------------------------------------ summary
  {
    KvTable t;
    t.text("Run", "#" + rid + " " + run.value("kind", ""));
    t.row("State",
          "<b>" + esc(run.value("state", "-")) + "</b>" +
              (run.value("note", "").empty() ? "" : " (" + esc(run.value("note", "")) + ")"));
    t.text("Started", utc(run.value("created_at_us", json())));
    t.text("Ended", utc(run.value("ended_at_us", json())));
    t.json_value("Cycles measured", at(summary, "cycles"));
    t.json_value("Poses / steps", at(summary, "poses"));
    t.json_value("Wall time [s]", at(summary, "wall_s"));
    t.json_value("Time scale (simulation)", at(summary, "time_scale"));
    t.json_value("Request", run.value("params", json()));
    if (!rows_.empty()) {
      std::size_t within = 0;
      std::size_t stated = 0;
      for (const auto& r : rows_) {
        if (std::isfinite(r.uncertainty)) {
          ++stated;
          if (r.within_iso_fraction()) ++within;
        }
      }
      t.text("Characteristics", std::to_string(rows_.size()) + " computed, " +
                                    std::to_string(stated) + " with a stated uncertainty, " +
                                    std::to_string(within) + " of them with U ≤ 25 % of the value");
    }
    if (ch.contains("error")) t.text("Analysis error", str(ch["error"]));
    o << section("summary", "1 Summary", t.html());
  }

  // ------------------------------------------------------------ robot
  {
    KvTable t;
    const json robot = at(cfg, "robot");
    const json st = at(d_.daemon_status, "robot");
    t.json_value("Controller link",
                 at(robot, "rsi").is_object()
                     ? json("KUKA RSI (cycle " + str(at(robot, "rsi/cycle_ms")) + " ms, " +
                            str(at(robot, "rsi/sentype")) + ") + EthernetKRL")
                     : json());
    t.json_value("EKI tool / base",
                 at(robot, "eki").is_object()
                     ? json(str(at(robot, "eki/tool")) + " / " + str(at(robot, "eki/base")))
                     : json());
    t.json_value("Workspace limits x [mm]", at(robot, "limits/x_mm"));
    t.json_value("Workspace limits y [mm]", at(robot, "limits/y_mm"));
    t.json_value("Workspace limits z [mm]", at(robot, "limits/z_mm"));
    t.json_value("Max LIN velocity [mm/s]", at(robot, "limits/max_lin_velocity_mm_s"));
    t.json_value("Max LIN acceleration [mm/s²]", at(robot, "limits/max_lin_acceleration_mm_s2"));
    const bool sim =
        at(cfg, "sim/krc/enabled").is_boolean() && at(cfg, "sim/krc/enabled").get<bool>();
    t.text("Robot", sim ? "simulated KRC (cellbench-sim), seed " + str(at(cfg, "sim/krc/seed")) +
                              ", kinematic imperfections " +
                              str(at(cfg, "sim/krc/imperfections/enabled"))
                        : "real controller (see the cell documentation for type and serial)");
    t.json_value("Robot link state (at report time)", at(st, "state"));
    o << section("robot", "2 Robot", t.html());
  }

  // ------------------------------------------------------------ cell
  {
    KvTable t;
    t.json_value("Tool", at(cfg, "tool/name"));
    t.json_value("Tool centre point, flange frame [mm]", at(cfg, "tool/p_flange_tool_mm"));
    t.json_value("Tool mass [kg]", at(cfg, "tool/mass_kg"));
    t.json_value("Tracker target (tool)", at(cfg, "tool/tracker_tool"));
    t.json_value("Interlocks (PLC)", at(cfg, "plc/modbus").is_object()
                                         ? json("Modbus " + str(at(cfg, "plc/modbus/transport")) +
                                                ", poll " + str(at(cfg, "plc/poll_ms")) + " ms")
                                         : json("none configured"));
    t.json_value("Configuration", at(d_.daemon_status, "config"));
    o << section("cell", "3 Cell", t.html());
  }

  // ------------------------------------------------------------ instrument
  {
    KvTable t;
    const json tr = at(cfg, "tracker");
    t.json_value("Instrument", tr.is_object() ? json("optical tracker, " + str(at(tr, "protocol")) +
                                                     " protocol over " + str(at(tr, "link")))
                                              : json());
    t.json_value("Frame rate [Hz]", at(tr, "frame_rate_hz"));
    if (at(tr, "tools").is_array()) {
      std::string tools;
      for (const auto& x : at(tr, "tools")) {
        tools += (tools.empty() ? "" : ", ") + str(at(x, "name")) + " (" +
                 str(at(x, "port_handle")) + ")";
      }
      t.text("Tools", tools);
    }
    const bool sim =
        at(cfg, "sim/tracker/enabled").is_boolean() && at(cfg, "sim/tracker/enabled").get<bool>();
    if (sim) {
      t.text("Simulated tracker", "noise σ " + str(at(cfg, "sim/tracker/noise_mm")) +
                                      " mm per axis, reported RMS " +
                                      str(at(cfg, "sim/tracker/rms_mm")) + " mm");
    }
    t.text("Position noise σ per axis (estimated from this run's frames)",
           fixed(d_.uncertainty.frame_noise_mm, 4) + " mm");
    t.text("Frames averaged per attained pose", fixed(d_.uncertainty.frames_per_pose, 0));
    t.text("Declared maximum permissible error (MPE)",
           d_.uncertainty.instrument_mpe_mm > 0.0
               ? fixed(d_.uncertainty.instrument_mpe_mm, 4) + " mm"
               : std::string("none declared (cellbench report --instrument-mpe-mm)"));
    t.json_value("Measuring frame", json("robot base frame (tracker data mapped with the "
                                         "calibration below)"));
    o << section("instrument", "4 Instrument", t.html());
  }

  // ------------------------------------------------------------ calibration
  {
    std::string body;
    const json& c = d_.calibration;
    const json r = c.is_object() ? c.value("result", json::object()) : json();
    if (!c.is_object()) {
      body = para("The run has no calibration.");
    } else {
      KvTable t;
      t.text("Calibration", "#" + str(c.value("id", json())) + " (" + str(c.value("kind", json())) +
                                "), " + utc(c.value("created_at_us", json())));
      t.text("Produced by run", c.value("run_id", json()).is_null()
                                    ? std::string("none (loaded with calibration.set)")
                                    : "#" + str(c["run_id"]));
      t.json_value("q_tracker_robot [w, x, y, z]", at(r, "q_tracker_robot"));
      t.json_value("t_tracker_robot [mm]", at(r, "t_tracker_robot_mm"));
      t.json_value("p_flange_tool [mm]", at(r, "p_flange_tool_mm"));
      t.json_value("Poses", at(r, "poses"));
      t.json_value("Residual RMS [mm]", at(r, "rms_mm"));
      t.json_value("Residual max [mm]", at(r, "max_mm"));
      t.json_value("σ̂ of one measurement [mm]", at(r, "sigma_mm"));
      t.json_value("Std rotation [rad]", at(r, "std_rotation_rad"));
      t.json_value("Std translation [mm]", at(r, "std_translation_mm"));
      t.json_value("Std p_flange_tool [mm]", at(r, "std_p_flange_tool_mm"));
      t.json_value("Predicted TRE at the cube centre (1σ, 3-D) [mm]", at(r, "tre_mm"));
      if (at(r, "rejected").is_array() && !at(r, "rejected").empty()) {
        t.json_value("Rejected poses", at(r, "rejected"));
      }
      body += t.html();
      const json resid = at(r, "residuals");
      if (resid.is_array() && !resid.empty()) {
        std::vector<std::string> cats;
        std::vector<double> vals;
        std::vector<bool> flags;
        for (const auto& e : resid) {
          cats.push_back(e.contains("label") ? str(e["label"]) : str(e.value("index", json())));
          vals.push_back(e.value("residual_mm", 0.0));
          flags.push_back(e.value("rejected", false));
        }
        SvgPlot p(1100, 300);
        p.set_id("calibration-residuals-plot")
            .set_title("Calibration residuals |r| per pose")
            .set_y_label("residual [mm]");
        p.add_bars(cats, vals, flags, 0);
        if (std::isfinite(num(r, "rms_mm"))) p.add_hline("RMS", num(r, "rms_mm"), 3, true);
        body += "<div id=\"calibration-residuals\">" +
                figure(p.render(),
                       "Residual of each calibration pose (tracker frame, mm); red: "
                       "rejected by the robust solve; dashed: RMS.") +
                "</div>";
      } else {
        body += small("No residuals: the calibration was loaded, not measured.");
      }
    }
    o << section("calibration", "5 Calibration", body);
  }

  // ------------------------------------------------------------ conditions
  {
    KvTable t;
    t.json_value("Test", at(ch, "test").is_null() ? json(test_name(run)) : at(ch, "test"));
    t.json_value("Characteristic / clause", at(ch, "program").is_object()
                                                ? json(str(at(ch, "program/characteristic")) +
                                                       " / " + str(at(ch, "program/clause")))
                                                : json());
    t.json_value("Cube centre, robot base [mm]", at(cfg, "cube/centre_robot_mm"));
    t.json_value("Cube side [mm]", at(cfg, "cube/side_mm"));
    t.json_value("Test plane", at(cfg, "cube/plane"));
    t.json_value("P2..P5 inset (fraction of the diagonal)", at(cfg, "cube/fraction"));
    t.json_value("Load [% of rated]", at(ch, "program/load_percent").is_null()
                                          ? at(run, "params/load_percent")
                                          : at(ch, "program/load_percent"));
    t.json_value("Tool mass (load) [kg]", at(cfg, "tool/mass_kg"));
    t.json_value("Velocity [% of rated]", at(summary, "velocity_percent"));
    t.json_value("Path velocity (commanded) [mm/s]", at(ch, "command/velocity_mm_s"));
    t.json_value("Path", at(ch, "command").is_object()
                             ? json(str(at(ch, "command/type")) + ", " +
                                    str(at(ch, "command/length_mm")) + " mm")
                             : json());
    t.json_value("Cycles (program)", at(ch, "program/cycles"));
    t.json_value("Warm-up cycles", at(run, "params/warm_up_cycles"));
    t.json_value("Duration [s] (drift)", at(ch, "program/duration_s"));
    t.json_value("Program notes", at(ch, "program/notes"));
    std::string body = t.html();
    // Commanded poses from the data.
    std::map<std::string, std::array<double, 3>> cmd;
    for (const auto& a : d_.attained) cmd.emplace(a.pose, a.cmd_mm);
    if (!cmd.empty()) {
      body +=
          "<h3>Commanded poses (robot base frame)</h3><table><tr><th>pose</th><th>x [mm]</th>"
          "<th>y [mm]</th><th>z [mm]</th></tr>";
      for (const auto& [name, c] : cmd) {
        body += "<tr><td>" + esc(name) + "</td><td class=\"num\">" + fixed(c[0], 3) +
                "</td><td class=\"num\">" + fixed(c[1], 3) + "</td><td class=\"num\">" +
                fixed(c[2], 3) + "</td></tr>";
      }
      body += "</table>";
    }
    if (d_.has_path_line) {
      body += para("Command line: " + vec_mm(d_.path_from_mm) + " → " + vec_mm(d_.path_to_mm) +
                   " mm (robot base frame).");
    }
    o << section("conditions", "6 Test conditions: cube, poses, loads, velocities", body);
  }

  // ------------------------------------------------------------ conventions
  {
    KvTable t;
    t.text("Frame",
           "robot base frame, mm; attained positions are tracker measurements of the "
           "target mapped with the calibration");
    t.text("Angles", "KUKA A, B, C (Z-Y'-X'') in degrees; a, b, c about X, Y, Z");
    t.text("Statistics", "sample standard deviations (n − 1); RP = l̄ + 3 S_l; AP = |G − P_c|");
    t.json_value("Orientation",
                 at(ch, "has_orientation").is_boolean() && !at(ch, "has_orientation").get<bool>()
                     ? json("not measured: " + str(at(ch, "note")))
                     : json());
    std::string body = t.html();
    if (at(ch, "conventions").is_object()) {
      KvTable c;
      const json conv = at(ch, "conventions");  // items() must not outlive its object
      for (const auto& [k, v] : conv.items()) c.text(k, str(v));
      body += "<h3>Analysis settings</h3>" + c.html();
    }
    if (at(ch, "settling_conventions").is_object()) {
      KvTable c;
      const json conv = at(ch, "settling_conventions");
      for (const auto& [k, v] : conv.items()) c.text(k, str(v));
      body += "<h3>Stabilisation settings</h3>" + c.html();
    }
    o << section("conventions", "7 Conventions", body);
  }

  // ------------------------------------------------------------ characteristics
  {
    std::string body;
    if (rows_.empty()) {
      body = para("No characteristics were computed for this run.");
    } else {
      body =
          "<table id=\"characteristics-table\"><tr><th>group</th><th>characteristic</th>"
          "<th>value</th><th>U (k = 2)</th><th>unit</th><th>n</th><th>clause</th>"
          "<th>U ≤ 25 %</th></tr>";
      for (const auto& r : rows_) {
        const bool stated = std::isfinite(r.uncertainty);
        body += std::string("<tr") + (stated && !r.within_iso_fraction() ? " class=\"warn\"" : "") +
                " data-name=\"" + esc(r.name) + "\" data-group=\"" + esc(r.group) + "\"><td>" +
                esc(r.group) + "</td><td>" + esc(r.name) + "</td><td class=\"num\">" +
                fixed(r.value, r.unit == "mm" ? 4 : 3) + "</td><td class=\"num\">" +
                (stated ? "± " + fixed(r.uncertainty, 4) : std::string("not stated")) +
                "</td><td>" + esc(r.unit) + "</td><td class=\"num\">" +
                (r.n ? std::to_string(r.n) : std::string()) + "</td><td>" + esc(r.clause) +
                "</td><td>" +
                (stated ? (r.within_iso_fraction() ? "<span class=\"ok\">yes</span>"
                                                   : "<span class=\"bad\">no</span>")
                        : std::string("-")) +
                "</td></tr>";
      }
      body += "</table>";
      body += small(
          "U: expanded measuring uncertainty (k = 2) from the model in section 9. "
          "ISO 9283 asks for an uncertainty below 25 % of the value measured; rows "
          "where it is not met are shaded (the characteristic is then dominated by "
          "the instrument).");
    }
    o << section("characteristics", "8 Characteristics", body);
  }

  // ------------------------------------------------------------ uncertainty
  {
    KvTable t;
    t.text("u of one attained pose, per axis (noise / √frames)",
           fixed(u_.pose_point_mm(), 5) + " mm");
    t.text("u of one path point, per axis (frame noise)", fixed(u_.path_point_mm(), 5) + " mm");
    t.text("u of the registration, per axis (TRE / √3)",
           std::isfinite(d_.uncertainty.registration_tre_mm)
               ? fixed(u_.registration_mm(), 5) + " mm"
               : std::string("unknown (no predicted TRE: e.g. a loaded calibration); taken as 0"));
    t.text("u of the declared MPE, per axis (MPE / √3)", fixed(u_.instrument_mm(), 5) + " mm");
    t.text("u of a path speed (√2 noise / frame period)", fixed(u_.speed_mm_s(), 4) + " mm/s");
    t.text("u of orientation (calibration rotation std)",
           std::isfinite(u_.orientation_deg()) ? fixed(u_.orientation_deg(), 5) + " deg"
                                               : std::string("unknown"));
    std::string body = t.html();
    body +=
        "<ul class=\"small\">"
        "<li>AP, AT, CR: √(u_reg² + u_MPE² + u_point²/n)</li>"
        "<li>RP, RT: 3.615 u_point (the RP the noise alone produces, ISO 9283 RP of an "
        "isotropic Gaussian cluster)</li>"
        "<li>AD, vAP, dAP: √(2 u_MPE² + 2 u_point²/n); RD: 3√2 u_point</li>"
        "<li>AV: 100 u_v / (v_c √(planes n)); RV: 300 u_v / v_c; FV: √2 u_v</li>"
        "<li>Times (stabilisation, posing time): not stated.</li></ul>";
    body += small(
        "U = 2 u. The registration error does not enter relative characteristics "
        "(a rigid transformation keeps distances and scatter); the MPE is treated as "
        "systematic over a cluster. See docs/report.md.");
    o << section("uncertainty", "9 Measuring uncertainty", body);
  }

  // ------------------------------------------------------------ plots
  {
    std::string body;
    // Pose clusters.
    std::map<std::string, std::vector<const AttainedPose*>> groups;
    std::vector<std::string> seen;  // in the order the run visited them
    for (const auto& a : d_.attained) {
      const std::string key = a.pose + (a.direction.empty() ? "" : " dir " + a.direction);
      if (!groups.count(key)) seen.push_back(key);
      groups[key].push_back(&a);
    }
    // Plots in the order of the characteristics table (P1, P2, ...), then any pose without one.
    std::vector<std::string> order;
    std::map<std::string, double> rp;
    for (const auto& r : rows_) {
      if (r.name != "RP_l") continue;
      rp[r.group] = r.value;
      if (groups.count(r.group) && std::find(order.begin(), order.end(), r.group) == order.end()) {
        order.push_back(r.group);
      }
    }
    for (const auto& key : seen) {
      if (std::find(order.begin(), order.end(), key) == order.end()) order.push_back(key);
    }
    if (!groups.empty()) {
      body += "<section id=\"pose-clusters\"><h3>Pose clusters</h3>";
      body += small(
          "Attained positions relative to their barycentre G, in the XY and XZ "
          "planes of the robot base frame (µm); dashed circle: the RP sphere (radius "
          "RP_l) about G. AP is the distance of G from the commanded pose.");
      body += "<div class=\"grid\">";
      int k = 0;
      for (const auto& key : order) {
        const auto& g = groups[key];
        std::array<double, 3> bc{};
        for (const auto* a : g) {
          for (std::size_t i = 0; i < 3; ++i) {
            bc[i] += a->attained_mm[i] / static_cast<double>(g.size());
          }
        }
        const double r_um = rp.count(key) ? rp[key] * 1000.0 : kNaN;
        for (const auto& view : {std::pair<std::size_t, const char*>{1, "XY"}, {2, "XZ"}}) {
          std::vector<double> x;
          std::vector<double> y;
          for (const auto* a : g) {
            x.push_back((a->attained_mm[0] - bc[0]) * 1000.0);
            y.push_back((a->attained_mm[view.first] - bc[view.first]) * 1000.0);
          }
          SvgPlot p(270, 250);
          p.set_id("cluster-" + std::to_string(k) + "-" + view.second)
              .set_title(key + " " + view.second)
              .set_x_label("x − G [µm]")
              .set_y_label(std::string(view.first == 1 ? "y" : "z") + " − G [µm]")
              .set_equal_aspect(true);
          p.add_points("", x, y, k);
          if (std::isfinite(r_um)) p.add_circle("", 0.0, 0.0, r_um, 1, "rp-sphere");
          body += figure(p.render(), key + " " + view.second + ": n = " + std::to_string(g.size()) +
                                         (std::isfinite(r_um) ? ", RP_l = " + fixed(r_um, 1) + " µm"
                                                              : std::string()));
        }
        ++k;
      }
      body += "</div></section>";
    }
    // Path deviation.
    if (!d_.path_passes.empty()) {
      SvgPlot p(1100, 340);
      p.set_id("path-deviation-plot")
          .set_title("Path deviation along the path, per cycle")
          .set_x_label("arc length s along the command path [mm]")
          .set_y_label("|crossing − command| [mm]")
          .set_y_from_zero(true);
      for (const auto& pass : d_.path_passes) {
        p.add_line("cycle " + std::to_string(pass.cycle), pass.s_mm, pass.deviation_mm,
                   pass.cycle - 1);
      }
      const json planes = at(ch, "planes");
      if (planes.is_array()) {
        std::vector<double> s;
        std::vector<double> a;
        for (const auto& pl : planes) {
          if (pl.contains("s_mm") && pl.contains("AT_mm") && pl["AT_mm"].is_number()) {
            s.push_back(pl["s_mm"].get<double>());
            a.push_back(pl["AT_mm"].get<double>());
          }
        }
        if (!s.empty()) p.add_line("AT_i (barycentre)", s, a, 8, true);
      }
      std::string caption =
          "At each ISO 9283 normal plane: distance of the measured crossing point from the "
          "command point (tracker, robot base frame). Max per cycle:";
      for (const auto& pass : d_.path_passes) {
        caption += " " + std::to_string(pass.cycle) + ": " + fixed(pass.max_deviation_mm, 3) +
                   " mm" +
                   (pass.missing ? " (" + std::to_string(pass.missing) + " planes missed)"
                                 : std::string()) +
                   ";";
      }
      body += "<section id=\"path-deviation\"><h3>Path deviation</h3>" +
              figure(p.render(), caption) + "</section>";
    }
    // Velocity profile.
    if (!d_.velocity.empty() || !d_.path_passes.empty()) {
      body += "<section id=\"velocity-profile\"><h3>Velocity profile</h3><div class=\"grid\">";
      if (!d_.velocity.empty()) {
        SvgPlot p(1100, 320);
        p.set_id("velocity-profile-plot")
            .set_title("Path speed over time, per cycle")
            .set_x_label("time from the start of the pass [s]")
            .set_y_label("speed [mm/s]")
            .set_y_from_zero(true);
        for (const auto& v : d_.velocity) {
          p.add_line("cycle " + std::to_string(v.cycle), v.t_s, v.v_mm_s, v.cycle - 1);
        }
        if (std::isfinite(d_.command_velocity_mm_s)) {
          p.add_hline("commanded", d_.command_velocity_mm_s, 8, true);
        }
        body += figure(p.render(), "Speed from " + d_.velocity_source + ".");
      }
      bool any = false;
      for (const auto& pass : d_.path_passes) any = any || !pass.speed_mm_s.empty();
      if (any) {
        SvgPlot p(1100, 300);
        p.set_id("velocity-planes-plot")
            .set_title("Path speed at the normal planes (tracker), per cycle")
            .set_x_label("arc length s [mm]")
            .set_y_label("speed [mm/s]")
            .set_y_from_zero(true);
        for (const auto& pass : d_.path_passes) {
          p.add_line("cycle " + std::to_string(pass.cycle), pass.s_mm, pass.speed_mm_s,
                     pass.cycle - 1);
        }
        if (std::isfinite(d_.command_velocity_mm_s)) {
          p.add_hline("commanded", d_.command_velocity_mm_s, 8, true);
        }
        body += figure(p.render(),
                       "ISO 9283 8.6 speed at each plane crossing: chord over the "
                       "two tracker frames straddling the plane.");
      }
      body += "</div></section>";
    }
    if (body.empty()) body = para("No pose or path data to plot.");
    o << section("plots", "10 Plots", body);
  }

  // ------------------------------------------------------------ alarms, latency, path metrics
  {
    std::string body;
    const json alarms = res.value("alarms", json());
    if (alarms.is_array()) {
      body += para("Drift alarms: " +
                   (alarms.empty() ? std::string("none") : std::to_string(alarms.size())));
      for (const auto& a : alarms) body += small(str(a));
    }
    const json lat = res.value("latency", json());
    if (lat.is_object()) {
      const bool estimated = lat.value("estimates", 0) > 0 && lat.contains("latency_s");
      body += para("Robot → tracker latency: " +
                   (estimated ? fixed(num(lat, "latency_s") * 1000.0, 2) + " ms (" +
                                    str(lat["estimates"]) + " estimates)"
                              : std::string("not estimated")) +
                   (lat.contains("note") ? " (" + str(lat["note"]) + ")" : std::string()));
    }
    const json pm = res.value("path_metrics", json());
    if (pm.is_array() && !pm.empty()) {
      body +=
          "<table><tr><th>motion</th><th>cycle</th><th>samples</th><th>max vs command "
          "[mm]</th><th>rms vs command [mm]</th><th>max vs robot [mm]</th><th>length "
          "[mm]</th><th>duration [s]</th></tr>";
      for (const auto& m : pm) {
        body += "<tr><td>" + esc(str(m.value("label", json()))) + "</td><td class=\"num\">" +
                esc(str(m.value("cycle", json()))) + "</td><td class=\"num\">" +
                esc(str(m.value("samples", json()))) + "</td><td class=\"num\">" +
                fixed(num(m, "vs_command/max_mm"), 3) + "</td><td class=\"num\">" +
                fixed(num(m, "vs_command/rms_mm"), 3) + "</td><td class=\"num\">" +
                fixed(num(m, "vs_robot/max_mm"), 3) + "</td><td class=\"num\">" +
                fixed(num(m, "length_mm"), 1) + "</td><td class=\"num\">" +
                fixed(num(m, "duration_s"), 3) + "</td></tr>";
      }
      body += "</table>";
    }
    if (body.empty()) body = para("None recorded.");
    o << section("alarms", "11 Alarms, latency and recorded motions", body);
  }

  // ------------------------------------------------------------ history
  {
    std::string body =
        "<table><tr><th>time</th><th>from</th><th>to</th><th>event</th>"
        "<th>note</th></tr>";
    for (const auto& t : run.value("transitions", json::array())) {
      body += "<tr><td>" + esc(utc(t.value("t_us", json()))) + "</td><td>" +
              esc(str(t.value("from", json()))) + "</td><td>" + esc(str(t.value("to", json()))) +
              "</td><td>" + esc(str(t.value("event", json()))) + "</td><td>" +
              esc(str(t.value("note", json()))) + "</td></tr>";
    }
    body += "</table>";
    o << section("history", "12 Run history", body);
  }

  // ------------------------------------------------------------ files, notes
  {
    std::string body = "<ul>";
    for (const auto& [name, rows] : d_.data_files) {
      body += "<li><a href=\"" + esc(name) + "\">" + esc(name) + "</a> (" + std::to_string(rows) +
              " rows)</li>";
    }
    body += "</ul>";
    o << section("files", "13 Data files", body);
    std::string notes = "<ul>";
    for (const auto& n : d_.notes) notes += "<li>" + esc(n) + "</li>";
    notes += "</ul>";
    o << section("notes", "14 Notes", notes);
  }
  o << "</body></html>\n";
  return o.str();
}

}  // namespace cellbench::report
