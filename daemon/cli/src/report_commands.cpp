#include "cellbench/cli/report_commands.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/csv_table.hpp"
#include "cellbench/cli/daemon_connection.hpp"
#include "cellbench/iso9283/test_cube.hpp"
#include "cellbench/report/html_text.hpp"
#include "cellbench/report/report_data.hpp"
#include "cellbench/report/report_renderer.hpp"
#include "cellbench/report/sample_analysis.hpp"

namespace cellbench::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The report could not be made from what the daemon exported.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

json read_json_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw ReportInputError(p.string() + ": cannot open (written by cellbenchd?)");
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded()) throw ReportInputError(p.string() + ": not valid JSON");
  return j;
}

json read_json_if(const fs::path& p) { return fs::exists(p) ? read_json_file(p) : json(); }

void write_file(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".partial";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw ReportInputError("cannot write " + tmp.string());
  }
  fs::rename(tmp, p);
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

int plane_number(const std::string& name) {
  static const std::array<const char*, 4> kNames{"C1-C2-C7-C8", "C2-C3-C8-C5", "C3-C4-C5-C6",
                                                 "C4-C1-C6-C7"};
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (name == kNames[i]) return static_cast<int>(i) + 1;
  }
  return 1;
}

std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The port handle of the tracker tool that is the test target (config tool.tracker_tool).
std::optional<long> target_port_handle(const json& cfg) {
  if (!cfg.is_object()) return std::nullopt;
  const std::string name = cfg.value("tool", json::object()).value("tracker_tool", "");
  for (const auto& t : cfg.value("tracker", json::object()).value("tools", json::array())) {
    if (t.value("name", "") == name && t.contains("port_handle") && t["port_handle"].is_string()) {
      try {
        return std::stol(t["port_handle"].get<std::string>(), nullptr, 16);
      } catch (const std::exception&) {
        return std::nullopt;
      }
    }
  }
  return std::nullopt;
}

struct Samples {
  std::vector<std::int64_t> t_host_us;
  report::SampleTrack track;  ///< t_s in program seconds from the first sample
};

/// Visible tracker frames of the target, mapped into the robot base frame with the calibration.
Samples tracker_track(const CsvTable& t, const json& cal_result, std::optional<long> handle,
                      double time_scale) {
  Samples s;
  const auto ct = t.require_column("t_host_us");
  const auto cv = t.require_column("visible");
  const auto ch = t.require_column("port_handle");
  const auto cx = t.require_column("x");
  const auto cy = t.require_column("y");
  const auto cz = t.require_column("z");
  Eigen::Quaterniond q(1, 0, 0, 0);
  Eigen::Vector3d tr = Eigen::Vector3d::Zero();
  const json jq = cal_result.value("q_tracker_robot", json());
  const json jt = cal_result.value("t_tracker_robot_mm", json());
  const bool mapped = jq.is_array() && jq.size() == 4 && jt.is_array() && jt.size() == 3;
  if (mapped) {
    q = Eigen::Quaterniond(jq[0].get<double>(), jq[1].get<double>(), jq[2].get<double>(),
                           jq[3].get<double>())
            .normalized();
    tr = Eigen::Vector3d(jt[0].get<double>(), jt[1].get<double>(), jt[2].get<double>());
  }
  const Eigen::Matrix3d Rt = q.toRotationMatrix().transpose();
  for (std::size_t i = 0; i < t.row_count(); ++i) {
    if (t.text(i, cv) != "1") continue;
    if (handle && static_cast<long>(t.number(i, ch)) != *handle) continue;
    const Eigen::Vector3d p(t.number(i, cx), t.number(i, cy), t.number(i, cz));
    const auto us = static_cast<std::int64_t>(t.number(i, ct));
    if (!s.t_host_us.empty() && us <= s.t_host_us.back()) continue;
    s.t_host_us.push_back(us);
    s.track.p_mm.push_back(arr(mapped ? Eigen::Vector3d(Rt * (p - tr)) : p));
  }
  for (const auto us : s.t_host_us) {
    s.track.t_s.push_back(static_cast<double>(us - (s.t_host_us.empty() ? 0 : s.t_host_us[0])) *
                          1e-6 * time_scale);
  }
  return s;
}

struct ReportOptions {
  DaemonConnection conn;
  std::int64_t run = 0;
  std::string out;
  double mpe_mm = 0.0;
  bool quiet = false;
};

int make_report(CommandContext& ctx, const ReportOptions& o) {
  const fs::path out = fs::absolute(o.out).lexically_normal();
  const fs::path data = out / "data";
  auto client = o.conn.connect();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw ReportInputError("cannot create " + out.string() + ": " + ec.message());

  json status;
  try {
    status = rpc_call(client, "status");
  } catch (const RpcFailure&) {
    status = json();
  }
  const json exported = rpc_result(client.call(
      "runs.export", json{{"id", o.run}, {"dir", data.string()}}.dump(), std::chrono::minutes(10)));

  report::ReportData d;
  d.run = read_json_file(data / "run.json");
  d.results = read_json_file(data / "results.json");
  d.calibration = read_json_if(data / "calibration.json");
  const json cfg_file = read_json_if(data / "config.json");
  d.config = cfg_file.is_object() ? cfg_file.value("config", json()) : json();
  d.daemon_status = status;
  d.generated_utc = now_utc();
  d.generator = "cellbench report (cellbenchd " +
                (status.is_object() ? status.value("version", std::string("?")) : "?") + ")";
  for (const auto& f : exported.value("files", json::array())) {
    d.data_files.emplace_back("data/" + f.value("name", ""), f.value("rows", std::int64_t{0}));
  }
  if (d.calibration.is_object() && d.calibration.value("run_id", json()).is_number_integer()) {
    try {
      d.calibration_run = rpc_call(client, "runs.get", json{{"id", d.calibration["run_id"]}});
    } catch (const RpcFailure&) {
      d.notes.push_back("the run that produced the calibration is no longer stored");
    }
  }
  const json cal_result =
      d.calibration.is_object() ? d.calibration.value("result", json::object()) : json::object();
  const json summary = d.results.value("summary", json::object());
  const double time_scale =
      summary.value("time_scale", json(1.0)).is_number() ? summary.value("time_scale", 1.0) : 1.0;
  const json ch = d.results.value("characteristics", json::object());

  // Attained poses.
  const CsvTable poses = CsvTable::read_file((data / "attained_poses.csv").string());
  std::vector<std::int64_t> pose_times;
  if (poses.row_count() > 0) {
    const auto cp = poses.require_column("pose");
    const auto cc = poses.require_column("cycle");
    const auto cd = poses.find_column("direction");
    const auto ct = poses.find_column("t_host_us");
    const std::array<std::size_t, 3> cmd{poses.require_column("cmd_x"),
                                         poses.require_column("cmd_y"),
                                         poses.require_column("cmd_z")};
    const std::array<std::size_t, 3> att{poses.require_column("x"), poses.require_column("y"),
                                         poses.require_column("z")};
    for (std::size_t i = 0; i < poses.row_count(); ++i) {
      report::AttainedPose a;
      a.pose = poses.text(i, cp);
      if (ct) pose_times.push_back(static_cast<std::int64_t>(poses.number(i, *ct)));
      // The stationary measurement that ends a path-type run is no pose cluster.
      if (a.pose == "end") continue;
      a.cycle = static_cast<int>(poses.number(i, cc));
      if (cd) a.direction = poses.text(i, *cd);
      for (std::size_t k = 0; k < 3; ++k) {
        a.cmd_mm[k] = poses.number(i, cmd[k]);
        a.attained_mm[k] = poses.number(i, att[k]);
      }
      d.attained.push_back(std::move(a));
    }
  }

  // Tracker frames: noise, frame period, frames per pose; path passes.
  const CsvTable trk = CsvTable::read_file((data / "tracker_samples.csv").string());
  const Samples tracker = tracker_track(trk, cal_result, target_port_handle(d.config), time_scale);
  // The noise from the frames of the stationary measurement windows (moving, the target's
  // accelerations would count as noise); without attained poses from all frames.
  const double window_s = d.config.is_object()
                              ? d.config.value("run", json::object()).value("measure_window_s", 1.0)
                              : 1.0;
  const auto half_us = static_cast<std::int64_t>(0.5 * window_s / time_scale * 1e6);
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  std::vector<double> counts;
  for (const auto t : pose_times) {
    const auto lo =
        std::lower_bound(tracker.t_host_us.begin(), tracker.t_host_us.end(), t - half_us);
    const auto hi =
        std::upper_bound(tracker.t_host_us.begin(), tracker.t_host_us.end(), t + half_us);
    counts.push_back(static_cast<double>(hi - lo));
    if (hi - lo >= 3) {
      windows.emplace_back(static_cast<std::size_t>(lo - tracker.t_host_us.begin()),
                           static_cast<std::size_t>(hi - tracker.t_host_us.begin()) - 1);
    }
  }
  const bool from_windows = !windows.empty();
  if (!from_windows) windows = report::stationary_ranges(tracker.track);
  d.uncertainty.frame_noise_mm = windows.empty()
                                     ? report::estimate_noise_mm(tracker.track)
                                     : report::estimate_noise_mm(tracker.track, windows);
  d.uncertainty.instrument_mpe_mm = o.mpe_mm;
  d.uncertainty.registration_tre_mm = cal_result.contains("tre_mm") &&
                                              cal_result["tre_mm"].is_number() &&
                                              cal_result["tre_mm"].get<double>() > 0.0
                                          ? cal_result["tre_mm"].get<double>()
                                          : std::numeric_limits<double>::quiet_NaN();
  if (cal_result.contains("std_rotation_rad") && cal_result["std_rotation_rad"].is_array()) {
    double m = 0.0;
    for (const auto& v : cal_result["std_rotation_rad"]) m = std::max(m, v.get<double>());
    if (m > 0.0) d.uncertainty.rotation_std_deg = m * 57.29577951308232;
  }
  {
    std::vector<double> dt;
    for (std::size_t i = 1; i < tracker.track.t_s.size(); ++i) {
      dt.push_back(tracker.track.t_s[i] - tracker.track.t_s[i - 1]);
    }
    d.uncertainty.frame_period_s = median(dt);
    const double m = median(counts);
    d.uncertainty.frames_per_pose = std::isfinite(m) && m >= 1.0 ? m : 1.0;
  }
  d.notes.push_back(
      "position noise estimated from the visible tracker frames of the target (" +
      std::to_string(tracker.track.p_mm.size()) + " frames; " +
      (windows.empty() ? std::string("all of them")
       : from_windows
           ? "those of the " + std::to_string(windows.size()) + " stationary measurement windows"
           : "those of " + std::to_string(windows.size()) +
                 " blocks of 15 frames within 0.1 mm, where the target stood still") +
      ") by the median absolute second difference");
  d.notes.push_back(
      "frames per attained pose: median number of tracker frames within the "
      "averaging window (run.measure_window_s) about each attained pose");

  // Linear path tests: the command line P2 -> P4 of the cube, passes cut from the tracker track.
  const json command = ch.value("command", json());
  if (command.is_object() && command.value("type", "") == "line" && d.config.is_object() &&
      d.config.contains("cube")) {
    const json cube = d.config["cube"];
    const auto c = cube.value("centre_robot_mm", std::vector<double>{0, 0, 0});
    const iso9283::TestCube tc(Eigen::Vector3d(c.at(0), c.at(1), c.at(2)),
                               cube.value("side_mm", 500.0));
    const iso9283::CubePoses cp =
        tc.poses(plane_number(cube.value("plane", "C1-C2-C7-C8")), cube.value("fraction", 0.1));
    d.has_path_line = true;
    d.path_from_mm = arr(cp.pose(2));
    d.path_to_mm = arr(cp.pose(4));
    d.command_velocity_mm_s =
        command.value("velocity_mm_s", std::numeric_limits<double>::quiet_NaN());
    auto passes = report::find_line_passes(tracker.track, d.path_from_mm, d.path_to_mm);
    const auto cycles = static_cast<std::size_t>(command.value("cycles", 0));
    if (cycles > 0 && passes.size() > cycles) {
      d.notes.push_back("path: " + std::to_string(passes.size()) + " passes found, the first " +
                        std::to_string(passes.size() - cycles) +
                        " taken as warm-up (the run measured " + std::to_string(cycles) + ")");
      passes.erase(passes.begin(),
                   passes.begin() + static_cast<std::ptrdiff_t>(passes.size() - cycles));
      for (std::size_t i = 0; i < passes.size(); ++i) passes[i].cycle = static_cast<int>(i) + 1;
    } else if (cycles > 0 && passes.size() < cycles) {
      d.notes.push_back("path: only " + std::to_string(passes.size()) + " complete passes of " +
                        std::to_string(cycles) + " cycles found in the tracker samples");
    }
    report::measure_line_deviation(tracker.track, d.path_from_mm, d.path_to_mm, passes);
    d.notes.push_back(
        "path deviation: tracker frames mapped into the robot base frame with the "
        "run's calibration, cut into passes P2 → P4 along the command line, each "
        "pass associated with the ISO 9283 normal planes (iso9283 library)");
    // Velocity profile over time from the tracker frames of each pass (the measured TCP). The
    // robot's RIst samples are not used: on the time-scaled simulated cell their host times come
    // in bursts and their positions step with the host's scheduling, which a speed magnifies.
    for (const auto& p : passes) {
      std::vector<double> t;
      report::VelocityTrace v;
      v.cycle = p.cycle;
      // From 0.3 s before the pass to 0.3 s after it: the start and the stop are part of the
      // profile (the pass itself begins when the target is already on its way).
      const auto& ts = tracker.track.t_s;
      const auto from = static_cast<std::size_t>(
          std::lower_bound(ts.begin(), ts.end(), ts[p.first] - 0.3) - ts.begin());
      const auto to = static_cast<std::size_t>(
          std::upper_bound(ts.begin(), ts.end(), ts[p.last] + 0.3) - ts.begin());
      v.v_mm_s = report::speed_profile(tracker.track, from, to == 0 ? 0 : to - 1, 2, t);
      for (auto& x : t) x -= ts[p.first];
      v.t_s = std::move(t);
      if (!v.v_mm_s.empty()) d.velocity.push_back(std::move(v));
    }
    d.velocity_source =
        "the tracker frames (target position in the robot base frame, central differences over 5 "
        "frames; time 0 where the pass leaves the start)";
    for (const auto& p : passes) d.path_passes.push_back(p);
  } else if (command.is_object()) {
    d.notes.push_back("path deviation per cycle is drawn for linear path tests only");
  }

  const report::ReportRenderer r(d);
  write_file(out / "report.html", r.html());
  write_file(out / "results.json", r.results_json().dump(2) + "\n");
  write_file(out / "characteristics.csv", r.characteristics_csv());
  if (!o.quiet) {
    ctx.out << "report of run #" << o.run << " written to " << (out / "report.html").string()
            << "\n  " << r.rows().size() << " characteristics in "
            << (out / "characteristics.csv").string() << " and " << (out / "results.json").string()
            << "\n  data files in " << data.string() << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_report_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand(
      "report",
      "write the ISO 9283 test report of a stored run: DIR/report.html (self-contained, "
      "with plots), DIR/results.json, DIR/characteristics.csv and DIR/data/");
  cmd->add_option("run", o->run, "the run id")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out,
                  "directory to write into (created; DIR/data is written by cellbenchd, so it "
                  "must be able to write there)")
      ->required();
  cmd->add_option("--instrument-mpe-mm", o->mpe_mm,
                  "declared maximum permissible error of the tracker [mm], enters the measuring "
                  "uncertainty (default: none declared)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_flag("--quiet", o->quiet, "print nothing on success");
  o->conn.add_options(*cmd);
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      return run_guarded(ctx, [&] {
        try {
          return make_report(ctx, *o);
        } catch (const ReportInputError& e) {
          ctx.err << "cellbench report: " << e.what() << "\n";
          return static_cast<int>(kExitDataError);
        } catch (const CsvError& e) {
          ctx.err << "cellbench report: " << e.what() << "\n";
          return static_cast<int>(kExitDataError);
        } catch (const fs::filesystem_error& e) {
          ctx.err << "cellbench report: " << e.what() << "\n";
          return static_cast<int>(kExitDataError);
        }
      });
    };
  });
}

}  // namespace cellbench::cli
