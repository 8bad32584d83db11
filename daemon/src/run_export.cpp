#include "cellbench/daemon/run_export.hpp"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "cellbench/daemon/storage.hpp"

namespace cellbench::daemon {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Kind = RunExportError::Kind;

/// Shortest text that reads back to the same double, independent of the locale.
void put(std::string& line, double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  line.append(buf.data(), r.ptr);
}
void put(std::string& line, std::int64_t v) { line += std::to_string(v); }

json parse_or_text(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  return j.is_discarded() ? json(text) : j;
}

json optional_json(const std::optional<std::int64_t>& v) { return v ? json(*v) : json(nullptr); }

/// A file written under "NAME.partial" and renamed to NAME by commit().
class ExportFile {
 public:
  ExportFile(const fs::path& dir, std::string name)
      : name_(std::move(name)), final_(dir / name_), temp_(dir / (name_ + ".partial")) {
    errno = 0;
    out_.open(temp_, std::ios::binary | std::ios::trunc);
    if (!out_) fail("cannot create");
  }
  ExportFile(const ExportFile&) = delete;
  ExportFile& operator=(const ExportFile&) = delete;
  ~ExportFile() {
    if (!committed_) {
      out_.close();
      std::error_code ignored;
      fs::remove(temp_, ignored);
    }
  }

  void line(const std::string& text) {
    out_ << text << '\n';
    if (!out_) fail("cannot write");
  }
  void row(const std::string& text) {
    line(text);
    ++rows_;
  }
  void set_rows(std::int64_t rows) { rows_ = rows; }

  ExportedFile commit() {
    out_.flush();
    out_.close();
    if (!out_) fail("cannot write");
    std::error_code ec;
    fs::rename(temp_, final_, ec);
    if (ec) {
      throw RunExportError(Kind::kIo, "export: cannot rename " + temp_.string() + " to " +
                                          final_.string() + ": " + ec.message());
    }
    committed_ = true;
    return {name_, rows_};
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int err = errno;
    throw RunExportError(Kind::kIo, "export: " + what + " " + temp_.string() + ": " +
                                        (err != 0 ? std::strerror(err) : "I/O error"));
  }

  std::string name_;
  fs::path final_;
  fs::path temp_;
  std::ofstream out_;
  std::int64_t rows_ = 0;
  bool committed_ = false;
};

/// True when the run's pose characteristics include orientation (a 6-DoF target); a single
/// marker measures positions only, and then the attained orientation columns are not data.
bool has_orientation(const json& results) {
  const auto it = results.find("characteristics");
  if (it == results.end() || !it->is_object() || !it->contains("poses")) return false;
  for (const auto& p : (*it)["poses"]) {
    if (p.is_object() && p.contains("AP_a")) return true;
  }
  return false;
}

ExportedFile write_attained_poses(const Storage& storage, const RunRecord& run, const json& results,
                                  const fs::path& dir) {
  const auto poses = storage.attained_poses(run.id);
  const bool orientation = has_orientation(results);
  bool directions = false;
  for (const auto& p : poses) directions = directions || !p.direction.empty();

  ExportFile f(dir, "attained_poses.csv");
  f.line("# cellbench run " + std::to_string(run.id) + " (" + run.kind +
         "): ISO 9283 pose data, robot base frame, mm" + (orientation ? ", deg" : ""));
  f.line(orientation ? "# orientation: KUKA A,B,C deg, R = Rz(A) Ry(B) Rx(C)"
                     : "# positions only (single-marker target: no measured orientation)");
  std::string header = "pose,cycle,";
  if (directions) header += "direction,";
  header += "cmd_x,cmd_y,cmd_z,x,y,z,";
  if (orientation) header += "cmd_a,cmd_b,cmd_c,a,b,c,";
  header += "test,pose_index,t_host_us";
  f.line(header);
  for (const auto& p : poses) {
    std::string l = p.label.empty() ? "P" + std::to_string(p.pose_index) : p.label;
    l += ',';
    put(l, static_cast<std::int64_t>(p.cycle));
    l += ',';
    if (directions) l += (p.direction.empty() ? "-" : p.direction) + ",";
    const auto xyz = [&](const std::array<double, 6>& v, std::size_t from) {
      for (std::size_t i = from; i < from + 3; ++i) {
        put(l, v[i]);
        l += ',';
      }
    };
    xyz(p.commanded, 0);
    xyz(p.attained, 0);
    if (orientation) {
      xyz(p.commanded, 3);
      xyz(p.attained, 3);
    }
    l += p.test + ',';
    put(l, static_cast<std::int64_t>(p.pose_index));
    l += ',';
    put(l, p.t_host_us);
    f.row(l);
  }
  return f.commit();
}

ExportedFile write_robot_samples(const Storage& storage, std::int64_t run_id, const fs::path& dir) {
  ExportFile f(dir, "robot_samples.csv");
  f.line("# robot-reported flange pose (RIst, base frame: mm, KUKA A,B,C deg) and joints (deg)");
  f.line("t_host_us,ipoc,x,y,z,a,b,c,a1,a2,a3,a4,a5,a6");
  std::string l;
  storage.visit_robot_samples(run_id, [&](const RobotSample& s) {
    l.clear();
    put(l, s.t_host_us);
    l += ',';
    put(l, static_cast<std::int64_t>(s.ipoc));
    for (const double v : s.pose_robot) {
      l += ',';
      put(l, v);
    }
    for (const double v : s.joints_deg) {
      l += ',';
      put(l, v);
    }
    f.row(l);
  });
  return f.commit();
}

ExportedFile write_tracker_samples(const Storage& storage, std::int64_t run_id,
                                   const fs::path& dir) {
  ExportFile f(dir, "tracker_samples.csv");
  f.line("# tracker frames (tracker frame: mm, quaternion w,x,y,z); visible 0/1");
  f.line("t_host_us,t_device_us,frame,port_handle,visible,x,y,z,qw,qx,qy,qz,rms_mm,status");
  std::string l;
  storage.visit_tracker_samples(run_id, [&](const TrackerSample& s) {
    l.clear();
    put(l, s.t_host_us);
    l += ',';
    put(l, s.t_device_us);
    l += ',';
    put(l, static_cast<std::int64_t>(s.frame));
    l += ',';
    put(l, static_cast<std::int64_t>(s.port_handle));
    l += s.visible ? ",1" : ",0";
    for (const double v : s.p_tracker_mm) {
      l += ',';
      put(l, v);
    }
    for (const double v : s.q_tracker_tool) {
      l += ',';
      put(l, v);
    }
    l += ',';
    put(l, s.rms_error_mm);
    l += ',';
    put(l, static_cast<std::int64_t>(s.status));
    f.row(l);
  });
  return f.commit();
}

ExportedFile write_json(const fs::path& dir, const std::string& name, const json& value) {
  ExportFile f(dir, name);
  f.line(value.dump(2));
  f.set_rows(static_cast<std::int64_t>(value.size()));
  return f.commit();
}

json run_json(const Storage& storage, const RunRecord& run) {
  json transitions = json::array();
  for (const auto& t : storage.run_transitions(run.id)) {
    transitions.push_back(json{
        {"t_us", t.t_us}, {"from", t.from}, {"to", t.to}, {"event", t.event}, {"note", t.note}});
  }
  return json{{"id", run.id},
              {"kind", run.kind},
              {"state", run.state},
              {"params", parse_or_text(run.params_json)},
              {"created_at_us", run.created_at_us},
              {"updated_at_us", run.updated_at_us},
              {"ended_at_us", optional_json(run.ended_at_us)},
              {"config_id", optional_json(run.config_id)},
              {"calibration_id", optional_json(run.calibration_id)},
              {"note", run.note},
              {"transitions", transitions}};
}

}  // namespace

RunExportResult export_run(const Storage& storage, std::int64_t run_id, const fs::path& dir) {
  if (!dir.is_absolute()) {
    throw RunExportError(Kind::kRelativeDir,
                         "'dir' must be an absolute path (the daemon's working directory is not "
                         "the caller's), got '" +
                             dir.string() + "'");
  }
  const auto run = storage.get_run(run_id);
  if (!run) throw RunExportError(Kind::kNoSuchRun, "no run " + std::to_string(run_id));

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw RunExportError(Kind::kIo, "export: cannot create " + dir.string() + ": " + ec.message());
  }
  if (!fs::is_directory(dir, ec)) {
    throw RunExportError(Kind::kIo, "export: " + dir.string() + " is not a directory");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw RunExportError(Kind::kIo, "export: cannot write into " + dir.string() + ": " +
                                        std::strerror(errno) +
                                        " (the daemon writes the files as its own user)");
  }

  json results = json::object();
  for (const auto& r : storage.results(run_id)) results[r.name] = parse_or_text(r.value_json);

  RunExportResult out{dir, {}};
  out.files.push_back(write_json(dir, "run.json", run_json(storage, *run)));
  out.files.push_back(write_attained_poses(storage, *run, results, dir));
  out.files.push_back(write_robot_samples(storage, run_id, dir));
  out.files.push_back(write_tracker_samples(storage, run_id, dir));
  out.files.push_back(write_json(dir, "results.json", results));
  if (run->calibration_id) {
    if (const auto c = storage.get_calibration(*run->calibration_id)) {
      const json cal{{"id", c->id},
                     {"run_id", optional_json(c->run_id)},
                     {"kind", c->kind},
                     {"created_at_us", c->created_at_us},
                     {"result", parse_or_text(c->result_json)}};
      out.files.push_back(write_json(dir, "calibration.json", cal));
    }
  }
  if (run->config_id) {
    if (const auto c = storage.get_config_snapshot(*run->config_id)) {
      // The snapshot is {source, config}: the effective configuration the daemon ran with.
      json snap = parse_or_text(c->config_json);
      if (snap.is_object() && snap.contains("config")) snap = snap["config"];
      // The TCP token is a secret: not written into files that are handed around.
      if (snap.is_object() && snap.contains("daemon") && snap["daemon"].is_object() &&
          snap["daemon"].contains("tcp") && snap["daemon"]["tcp"].is_object() &&
          snap["daemon"]["tcp"].contains("token")) {
        snap["daemon"]["tcp"]["token"] = "(redacted)";
      }
      const json cfg{{"id", c->id},
                     {"created_at_us", c->created_at_us},
                     {"source", c->source},
                     {"config", snap}};
      out.files.push_back(write_json(dir, "config.json", cfg));
    }
  }
  return out;
}

}  // namespace cellbench::daemon
