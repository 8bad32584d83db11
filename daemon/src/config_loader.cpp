#include "cellbench/daemon/config_loader.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "cellbench/daemon/config_error.hpp"

namespace cellbench::daemon {

namespace detail {
std::string_view embedded_sim_json();  // generated from config/sim.json at build time
}

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string describe(const json& j) {
  std::string text = j.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean " + text;
    case json::value_t::string:
      return "a string " + text;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer " + text;
    case json::value_t::number_float:
      return "a number " + text;
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return text;
  }
}

std::string join(std::initializer_list<std::string_view> items) {
  std::string out;
  for (auto it = items.begin(); it != items.end(); ++it) {
    if (it != items.begin()) out += ", ";
    out += *it;
  }
  return out;
}

std::string fmt_double(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Collects issues; every reader reports through it so one run finds every problem.
struct Issues {
  std::vector<ConfigIssue> list;
  void add(std::string path, std::string message) {
    list.push_back({std::move(path), std::move(message)});
  }
};

/// Reads one JSON object: each accessor marks its key as known; finish() reports unknown keys.
class ObjectReader {
 public:
  ObjectReader(Issues& issues, const json& j, std::string path)
      : issues_(issues), j_(j), path_(std::move(path)) {
    if (!j_.is_object()) {
      issues_.add(path_, "expected an object, got " + describe(j_));
      ok_ = false;
    }
  }
  ObjectReader(const ObjectReader&) = delete;
  ObjectReader& operator=(const ObjectReader&) = delete;
  ~ObjectReader() {
    if (!ok_) return;
    for (const auto& [key, value] : j_.items()) {
      if (seen_.count(key) == 0) issues_.add(path_of(key), "unknown key");
    }
  }

  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] std::string path_of(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  [[nodiscard]] bool has(std::string_view key) const { return ok_ && j_.contains(key); }

  /// The value of `key`, or nullptr when absent (reported when required).
  const json* get(std::string_view key, bool required) {
    if (!ok_) return nullptr;
    seen_.insert(std::string(key));
    const auto it = j_.find(key);
    if (it == j_.end()) {
      if (required) issues_.add(path_of(key), "required key is missing");
      return nullptr;
    }
    return &*it;
  }

  void string(std::string_view key, std::string& out, bool required, bool allow_empty = false) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    if (!v->is_string()) return bad(key, "expected a string, got " + describe(*v));
    const auto s = v->get<std::string>();
    if (s.empty() && !allow_empty) return bad(key, "must not be empty");
    out = s;
  }

  void choice(std::string_view key, std::string& out, bool required,
              std::initializer_list<std::string_view> allowed) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    const std::string expected = "expected one of " + join(allowed);
    if (!v->is_string()) return bad(key, expected + ", got " + describe(*v));
    const auto s = v->get<std::string>();
    for (const auto a : allowed) {
      if (s == a) {
        out = s;
        return;
      }
    }
    bad(key, expected + ", got \"" + s + "\"");
  }

  void integer(std::string_view key, int& out, bool required, long long lo, long long hi) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    const std::string range = "an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
    if (v->is_number_unsigned() &&
        v->get<unsigned long long>() > static_cast<unsigned long long>(hi)) {
      return bad(key, "expected " + range + ", got " + v->dump());
    }
    if (!v->is_number_integer()) return bad(key, "expected " + range + ", got " + describe(*v));
    const auto n = v->get<long long>();
    if (n < lo || n > hi) return bad(key, "expected " + range + ", got " + std::to_string(n));
    out = static_cast<int>(n);
  }

  void unsigned_int(std::string_view key, unsigned& out, bool required) {
    int tmp = 0;
    const std::size_t before = issues_.list.size();
    integer(key, tmp, required, 0, 2147483647);
    if (issues_.list.size() == before && has(key)) out = static_cast<unsigned>(tmp);
  }

  /// A finite number in [lo, hi] (or (lo, hi] when lo_open).
  void number(std::string_view key, double& out, bool required, double lo, double hi,
              bool lo_open = false) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    const std::string range = std::string("a number in ") + (lo_open ? "(" : "[") + fmt_double(lo) +
                              ", " + fmt_double(hi) + "]";
    if (!v->is_number()) return bad(key, "expected " + range + ", got " + describe(*v));
    const double d = v->get<double>();
    if (!(lo_open ? d > lo : d >= lo) || !(d <= hi)) {
      return bad(key, "expected " + range + ", got " + fmt_double(d));
    }
    out = d;
  }

  void boolean(std::string_view key, bool& out, bool required) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    if (!v->is_boolean()) return bad(key, "expected true or false, got " + describe(*v));
    out = v->get<bool>();
  }

  void vec3(std::string_view key, std::array<double, 3>& out, bool required, double limit) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    if (!v->is_array() || v->size() != 3) {
      return bad(key, "expected an array of 3 numbers [x, y, z], got " + describe(*v));
    }
    std::array<double, 3> tmp{};
    for (std::size_t i = 0; i < 3; ++i) {
      const json& e = (*v)[i];
      if (!e.is_number() || !(std::abs(e.get<double>()) <= limit)) {
        issues_.add(path_of(key) + "[" + std::to_string(i) + "]",
                    "expected a number in [-" + fmt_double(limit) + ", " + fmt_double(limit) +
                        "], got " + describe(e));
        return;
      }
      tmp[i] = e.get<double>();
    }
    out = tmp;
  }

  /// [min, max] with min < max, each within +-limit.
  void range(std::string_view key, std::array<double, 2>& out, bool required, double limit) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number()) {
      return bad(key, "expected an array of 2 numbers [min, max], got " + describe(*v));
    }
    const double lo = (*v)[0].get<double>();
    const double hi = (*v)[1].get<double>();
    if (!(std::abs(lo) <= limit) || !(std::abs(hi) <= limit)) {
      return bad(key, "expected numbers in [-" + fmt_double(limit) + ", " + fmt_double(limit) +
                          "], got [" + fmt_double(lo) + ", " + fmt_double(hi) + "]");
    }
    if (!(lo < hi)) {
      return bad(key,
                 "min must be less than max, got [" + fmt_double(lo) + ", " + fmt_double(hi) + "]");
    }
    out = {lo, hi};
  }

  /// A unit quaternion [w, x, y, z] (norm within 1e-3 of 1; normalised on reading).
  void quaternion(std::string_view key, std::array<double, 4>& out, bool required) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    if (!v->is_array() || v->size() != 4) {
      return bad(key, "expected an array of 4 numbers [w, x, y, z], got " + describe(*v));
    }
    std::array<double, 4> q{};
    double n2 = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      const json& e = (*v)[i];
      if (!e.is_number() || !(std::abs(e.get<double>()) <= 1.0 + 1e-3)) {
        issues_.add(path_of(key) + "[" + std::to_string(i) + "]",
                    "expected a number in [-1, 1], got " + describe(e));
        return;
      }
      q[i] = e.get<double>();
      n2 += q[i] * q[i];
    }
    const double n = std::sqrt(n2);
    if (!(std::abs(n - 1.0) <= 1e-3)) {
      return bad(key, "expected a unit quaternion, its norm is " + fmt_double(n));
    }
    for (auto& c : q) c /= n;
    out = q;
  }

  /// Calls `f(reader)` for a nested object; absent optional objects return false.
  bool object(std::string_view key, bool required, const std::function<void(ObjectReader&)>& f) {
    const json* v = get(key, required);
    if (v == nullptr) return false;
    ObjectReader sub(issues_, *v, path_of(key));
    if (sub.ok()) f(sub);
    return sub.ok();
  }

  /// Calls `f(element, path)` for each element of an array.
  void array(std::string_view key, bool required, std::size_t min_size,
             const std::function<void(const json&, const std::string&)>& f) {
    const json* v = get(key, required);
    if (v == nullptr) return;
    if (!v->is_array()) return bad(key, "expected an array, got " + describe(*v));
    if (v->size() < min_size) {
      return bad(key, "expected at least " + std::to_string(min_size) + " element(s)");
    }
    for (std::size_t i = 0; i < v->size(); ++i) {
      f((*v)[i], path_of(key) + "[" + std::to_string(i) + "]");
    }
  }

  void bad(std::string_view key, std::string message) {
    issues_.add(path_of(key), std::move(message));
  }
  Issues& issues() { return issues_; }

 private:
  Issues& issues_;
  const json& j_;
  std::string path_;
  std::set<std::string> seen_;
  bool ok_ = true;
};

bool is_loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "::1" || host == "localhost" || host.rfind("127.", 0) == 0;
}

bool valid_ipv4_or_host(const std::string& host) {
  if (host.empty() || host.size() > 253) return false;
  for (const char c : host) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '-' || c == ':';
    if (!ok) return false;
  }
  return true;
}

std::string expand_home(const std::string& p) {
  if (p == "~" || p.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");  // NOLINT(concurrency-mt-unsafe): read once at start
    if (home != nullptr && *home != '\0') return std::string(home) + p.substr(1);
  }
  return p;
}

void read_daemon(ObjectReader& r, DaemonConfig& d, const fs::path& base_dir) {
  std::string state_dir;
  r.string("state_dir", state_dir, true);
  if (!state_dir.empty()) {
    const fs::path p = expand_home(state_dir);
    d.state_dir = (p.is_absolute() ? p : base_dir / p).lexically_normal().string();
  }
  std::string socket = "cellbench.sock";
  r.string("socket", socket, false);
  {
    const fs::path p = expand_home(socket);
    d.socket_relative = !p.is_absolute();
    d.socket_path = (p.is_absolute() ? p : fs::path(d.state_dir) / p).lexically_normal().string();
    // sockaddr_un::sun_path holds 108 bytes including the terminator.
    if (d.socket_path.size() > 107) {
      r.bad("socket", "the resolved path " + d.socket_path + " is longer than 107 bytes");
    }
  }
  r.object("tcp", false, [&](ObjectReader& t) {
    TcpControlConfig tcp;
    t.string("bind", tcp.bind, false);
    if (!is_loopback(tcp.bind))
      t.bad("bind", "must be a loopback address, got \"" + tcp.bind + "\"");
    t.integer("port", tcp.port, true, 0, 65535);
    t.string("token", tcp.token, true);
    if (t.has("token") && !tcp.token.empty() && tcp.token.size() < 16) {
      t.bad("token", "must be at least 16 characters long");
    }
    d.tcp = tcp;
  });
  r.object("log", false, [&](ObjectReader& l) {
    l.choice("level", d.log.level, false,
             {"trace", "debug", "info", "warn", "error", "critical", "off"});
  });
  r.object("debug", false,
           [&](ObjectReader& g) { g.boolean("allow_stall", d.debug.allow_stall, false); });
  r.integer("max_clients", d.max_clients, false, 1, 4096);
  r.integer("subscriber_queue_messages", d.subscriber_queue_messages, false, 8, 1000000);
  r.integer("sample_batch_interval_ms", d.sample_batch_interval_ms, false, 10, 200);
  r.integer("sample_queue_capacity", d.sample_queue_capacity, false, 1024, 10000000);
  r.integer("max_db_mb", d.max_db_mb, false, 0, 16777216);
}

void read_robot(ObjectReader& r, RobotConfig& robot) {
  r.object("rsi", true, [&](ObjectReader& s) {
    auto& rsi = robot.rsi;
    s.string("bind", rsi.bind, false);
    if (!valid_ipv4_or_host(rsi.bind)) s.bad("bind", "is not a host name or address");
    s.integer("port", rsi.port, true, 0, 65535);
    s.string("sentype", rsi.sentype, false);
    s.object("correction", false, [&](ObjectReader& c) {
      c.string("tag", rsi.correction.tag, false);
      for (const char ch : rsi.correction.tag) {
        const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                        (ch >= '0' && ch <= '9') || ch == '_';
        if (!ok) {
          c.bad("tag", "must be an XML element name (letters, digits, _), got \"" +
                           rsi.correction.tag + "\"");
          break;
        }
      }
      c.choice("type", rsi.correction.type, false, {"cartesian", "joint"});
    });
    s.integer("cycle_ms", rsi.cycle_ms, false, 4, 12);
    if (rsi.cycle_ms != 4 && rsi.cycle_ms != 12) {
      s.bad("cycle_ms", "expected 4 (#IPO_FAST) or 12 (#IPO), got " + std::to_string(rsi.cycle_ms));
    }
  });
  r.object("eki", true, [&](ObjectReader& e) {
    e.string("host", robot.eki.host, true);
    if (e.has("host") && !valid_ipv4_or_host(robot.eki.host)) {
      e.bad("host", "is not a host name or address");
    }
    e.integer("port", robot.eki.port, true, 0, 65535);
    e.integer("timeout_ms", robot.eki.timeout_ms, false, 10, 600000);
    e.integer("tool", robot.eki.tool, false, 0, 16);
    e.integer("base", robot.eki.base, false, 0, 16);
  });
  r.object("limits", false, [&](ObjectReader& l) {
    auto& m = robot.limits;
    l.range("x_mm", m.x_mm, false, 1e5);
    l.range("y_mm", m.y_mm, false, 1e5);
    l.range("z_mm", m.z_mm, false, 1e5);
    l.number("max_lin_velocity_mm_s", m.max_lin_velocity_mm_s, false, 0.0, 1e5, true);
    l.number("max_lin_acceleration_mm_s2", m.max_lin_acceleration_mm_s2, false, 0.0, 1e6, true);
    l.number("max_ptp_velocity_pct", m.max_ptp_velocity_pct, false, 0.0, 100.0, true);
    l.number("max_ptp_acceleration_pct", m.max_ptp_acceleration_pct, false, 0.0, 100.0, true);
    l.number("max_blend_mm", m.max_blend_mm, false, 0.0, 1e4);
  });
}

bool is_hex_handle(const std::string& s) {
  if (s.size() != 2) return false;
  for (const char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'A' && c <= 'F') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

void read_tracker(ObjectReader& r, TrackerConfig& t) {
  r.choice("link", t.link, true, {"tcp", "serial"});
  if (t.link == "tcp") {
    r.string("host", t.host, true);
    r.integer("port", t.port, false, 0, 65535);
    if (r.has("device")) r.bad("device", "only valid with link \"serial\"");
    if (r.has("baud")) r.bad("baud", "only valid with link \"serial\"");
    r.get("device", false);
    r.get("baud", false);
  } else {
    r.string("device", t.device, true);
    r.integer("baud", t.baud, false, 9600, 1228739);
    static constexpr std::array<int, 9> kBauds{9600,   14400,  19200,  38400,  57600,
                                               115200, 230400, 921600, 1228739};
    bool known = false;
    for (const int b : kBauds) known = known || b == t.baud;
    if (!known) {
      r.bad("baud",
            "expected one of the NDI rates 9600, 14400, 19200, 38400, 57600, 115200, 230400, "
            "921600, 1228739, got " +
                std::to_string(t.baud));
    }
    if (r.has("host")) r.bad("host", "only valid with link \"tcp\"");
    if (r.has("port")) r.bad("port", "only valid with link \"tcp\"");
    r.get("host", false);
    r.get("port", false);
  }
  r.choice("protocol", t.protocol, false, {"ndi", "line"});
  std::set<std::string> names;
  std::set<std::string> handles;
  r.array("tools", true, 1, [&](const json& e, const std::string& path) {
    ObjectReader tr(r.issues(), e, path);
    if (!tr.ok()) return;
    TrackerToolConfig tool;
    tr.string("name", tool.name, true);
    tr.string("port_handle", tool.port_handle, true);
    if (!tool.port_handle.empty() && !is_hex_handle(tool.port_handle)) {
      tr.bad("port_handle",
             "expected two hex digits (e.g. \"0A\"), got \"" + tool.port_handle + "\"");
    }
    tr.string("srom", tool.srom, false);
    if (!tool.name.empty() && !names.insert(tool.name).second) {
      tr.bad("name", "duplicate tool name \"" + tool.name + "\"");
    }
    if (!tool.port_handle.empty() && !handles.insert(tool.port_handle).second) {
      tr.bad("port_handle", "duplicate port handle \"" + tool.port_handle + "\"");
    }
    t.tools.push_back(tool);
  });
  r.number("frame_rate_hz", t.frame_rate_hz, false, 1.0, 1000.0);
}

void read_plc_input(ObjectReader& r, std::string_view key, PlcInputConfig& in) {
  r.object(key, false, [&](ObjectReader& o) {
    o.boolean("enabled", in.enabled, false);
    o.choice("table", in.table, false, {"discrete_input", "coil"});
    o.integer("address", in.address, in.enabled, 0, 65535);
    o.boolean("active_low", in.active_low, false);
  });
}

void read_plc_output(ObjectReader& r, std::string_view key, PlcOutputConfig& out) {
  r.object(key, false, [&](ObjectReader& o) {
    o.boolean("enabled", out.enabled, false);
    o.integer("address", out.address, out.enabled, 0, 65535);
  });
}

void read_plc(ObjectReader& r, PlcConfig& p) {
  r.object("modbus", true, [&](ObjectReader& m) {
    m.choice("transport", p.transport, false, {"tcp", "rtu"});
    if (p.transport == "tcp") {
      m.string("host", p.host, true);
      if (m.has("host") && !valid_ipv4_or_host(p.host))
        m.bad("host", "is not a host name or address");
      m.integer("port", p.port, false, 0, 65535);
      for (const char* key : {"device", "baud", "parity", "data_bits", "stop_bits"}) {
        if (m.has(key)) m.bad(key, "only valid with transport \"rtu\"");
        m.get(key, false);
      }
    } else {
      m.string("device", p.device, true);
      m.integer("baud", p.baud, false, 1200, 1000000);
      m.choice("parity", p.parity, false, {"N", "E", "O"});
      m.integer("data_bits", p.data_bits, false, 5, 8);
      m.integer("stop_bits", p.stop_bits, false, 1, 2);
      for (const char* key : {"host", "port"}) {
        if (m.has(key)) m.bad(key, "only valid with transport \"tcp\"");
        m.get(key, false);
      }
    }
    m.integer("unit_id", p.unit_id, false, 0, 247);
    m.integer("timeout_ms", p.timeout_ms, false, 10, 10000);
  });
  r.integer("poll_ms", p.poll_ms, false, 5, 10000);
  r.object("reconnect_ms", false, [&](ObjectReader& o) {
    o.integer("min", p.reconnect_min_ms, false, 10, 60000);
    o.integer("max", p.reconnect_max_ms, false, 10, 600000);
    if (p.reconnect_max_ms < p.reconnect_min_ms) o.bad("max", "must be at least min");
  });
  r.object("inputs", false, [&](ObjectReader& o) {
    read_plc_input(o, "door_closed", p.door_closed);
    read_plc_input(o, "estop_healthy", p.estop_healthy);
    read_plc_input(o, "robot_ready", p.robot_ready);
    std::set<std::pair<std::string, int>> used;
    for (const auto& [key, in] :
         {std::pair<const char*, const PlcInputConfig*>{"door_closed", &p.door_closed},
          {"estop_healthy", &p.estop_healthy},
          {"robot_ready", &p.robot_ready}}) {
      if (in->enabled && !used.insert({in->table, in->address}).second) {
        o.bad(std::string(key) + ".address",
              "another input uses " + in->table + " " + std::to_string(in->address));
      }
    }
    if (!p.door_closed.enabled && !p.estop_healthy.enabled && !p.robot_ready.enabled) {
      o.bad("door_closed", "at least one input must be enabled");
    }
  });
  r.object("outputs", false, [&](ObjectReader& o) {
    read_plc_output(o, "test_running", p.test_running);
    read_plc_output(o, "alarm", p.alarm);
    if (p.test_running.enabled && p.alarm.enabled && p.test_running.address == p.alarm.address) {
      o.bad("alarm.address", "is the test_running coil too");
    }
  });
}

void read_cube(ObjectReader& r, CubeConfig& c) {
  r.vec3("centre_robot_mm", c.centre_robot_mm, true, 1e5);
  r.number("side_mm", c.side_mm, true, 0.0, 1e4, true);
  r.choice("plane", c.plane, false, {"C1-C2-C7-C8", "C2-C3-C8-C5", "C3-C4-C5-C6", "C4-C1-C6-C7"});
  r.number("fraction", c.fraction, false, 0.0, 0.5, true);
}

void read_tool(ObjectReader& r, ToolConfig& t) {
  r.string("name", t.name, false);
  r.vec3("p_flange_tool_mm", t.p_flange_tool_mm, true, 1e4);
  r.string("tracker_tool", t.tracker_tool, true);
  r.number("mass_kg", t.mass_kg, false, 0.0, 1e4);
}

void read_test_plan(ObjectReader& r, std::vector<TestPlanEntry>& plan) {
  r.array("test_plan", false, 0, [&](const json& e, const std::string& path) {
    ObjectReader tr(r.issues(), e, path);
    if (!tr.ok()) return;
    TestPlanEntry entry;
    tr.choice("test", entry.test, true,
              {"pose", "multidirectional", "distance", "stabilisation", "path", "corner",
               "velocity", "posing_time", "drift"});
    tr.integer("cycles", entry.cycles, false, 1, 100000);
    tr.number("velocity_percent", entry.velocity_percent, false, 0.0, 100.0, true);
    tr.number("load_percent", entry.load_percent, false, 0.0, 100.0);
    plan.push_back(entry);
  });
}

void read_imperfections(ObjectReader& r, SimImperfectionsConfig& m) {
  r.boolean("enabled", m.enabled, false);
  r.number("joint_offset_sigma_deg", m.joint_offset_sigma_deg, false, 0.0, 1.0);
  r.number("link_length_sigma_mm", m.link_length_sigma_mm, false, 0.0, 10.0);
  r.number("repeatability_sigma_deg", m.repeatability_sigma_deg, false, 0.0, 0.1);
  r.number("backlash_deg", m.backlash_deg, false, 0.0, 0.1);
  r.number("servo_natural_hz", m.servo_natural_hz, false, 0.0, 100.0, true);
  r.number("servo_damping", m.servo_damping, false, 0.0, 2.0, true);
  r.number("path_lag_s", m.path_lag_s, false, 0.0, 0.1);
  r.number("velocity_ripple", m.velocity_ripple, false, 0.0, 0.2);
  r.number("ripple_hz", m.ripple_hz, false, 0.0, 100.0);
}

void read_sim(ObjectReader& r, SimConfig& s) {
  const auto device = [](ObjectReader& o, SimDeviceConfig& d) {
    o.boolean("enabled", d.enabled, true);
    o.unsigned_int("seed", d.seed, false);
  };
  r.object("krc", false, [&](ObjectReader& o) {
    device(o, s.krc);
    o.integer("rsi_timeout_cycles", s.krc.rsi_timeout_cycles, false, 1, 1000000);
    o.object("imperfections", false,
             [&](ObjectReader& m) { read_imperfections(m, s.krc.imperfections); });
  });
  r.object("tracker", false, [&](ObjectReader& o) {
    auto& t = s.tracker;
    device(o, t);
    o.number("noise_mm", t.noise_mm, false, 0.0, 10.0);
    o.number("rms_mm", t.rms_mm, false, 0.0, 10.0);
    o.number("latency_ms", t.latency_ms, false, 0.0, 1000.0);
    o.object("volume", false, [&](ObjectReader& v) {
      v.vec3("min_mm", t.volume_min_mm, true, 1e5);
      v.vec3("max_mm", t.volume_max_mm, true, 1e5);
      if (v.has("min_mm") && v.has("max_mm")) {
        for (std::size_t i = 0; i < 3; ++i) {
          if (!(t.volume_min_mm[i] < t.volume_max_mm[i])) {
            v.bad("max_mm", "must exceed min_mm on every axis (axis " + std::to_string(i) + ")");
            break;
          }
        }
      }
    });
  });
  r.object("plc", false, [&](ObjectReader& o) { device(o, s.plc); });
  r.object("truth", false, [&](ObjectReader& o) {
    o.object("T_tracker_robot", false, [&](ObjectReader& t) {
      t.quaternion("q", s.truth.q_tracker_robot, true);
      t.vec3("t_mm", s.truth.t_tracker_robot_mm, true, 1e5);
    });
    o.vec3("marker_offset_error_mm", s.truth.marker_offset_error_mm, false, 100.0);
  });
  r.number("time_scale", s.time_scale, false, 0.0, 100.0, true);
}

/// p in the tracker frame for a robot-frame point under the configured true T_tracker_robot.
std::array<double, 3> tracker_from_robot(const SimTruthConfig& t, const std::array<double, 3>& p) {
  const double w = t.q_tracker_robot[0];
  const double x = t.q_tracker_robot[1];
  const double y = t.q_tracker_robot[2];
  const double z = t.q_tracker_robot[3];
  const std::array<std::array<double, 3>, 3> R{{
      {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
      {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
      {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
  }};
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = R[i][0] * p[0] + R[i][1] * p[1] + R[i][2] * p[2] + t.t_tracker_robot_mm[i];
  }
  return out;
}

void read_run(ObjectReader& r, RunConfig& run) {
  r.object("settling", false, [&](ObjectReader& s) {
    s.number("tolerance_mm", run.settling.tolerance_mm, false, 0.0, 100.0, true);
    s.number("window_s", run.settling.window_s, false, 0.0, 60.0, true);
    s.number("timeout_s", run.settling.timeout_s, false, 0.0, 3600.0, true);
  });
  r.number("measure_window_s", run.measure_window_s, false, 0.0, 600.0, true);
  r.number("dwell_s", run.dwell_s, false, 0.0, 600.0);
  r.number("settle_dwell_s", run.settle_dwell_s, false, 0.0, 600.0);
  r.number("connect_timeout_s", run.connect_timeout_s, false, 0.0, 3600.0, true);
  r.number("move_timeout_s", run.move_timeout_s, false, 0.0, 3600.0, true);
  r.boolean("auto_resume", run.auto_resume, false);
  r.number("path_velocity_mm_s", run.path_velocity_mm_s, false, 0.0, 10000.0, true);
  r.vec3("orientation_abc_deg", run.orientation_abc_deg, false, 360.0);
  r.object("calibration", false, [&](ObjectReader& c) {
    c.integer("poses", run.calibration.poses, false, 6, 1000);
    c.number("tilt_deg", run.calibration.tilt_deg, false, 0.0, 60.0, true);
    c.number("twist_deg", run.calibration.twist_deg, false, 0.0, 180.0);
    c.unsigned_int("seed", run.calibration.seed, false);
  });
  r.object("validation", false, [&](ObjectReader& v) {
    v.integer("poses", run.validation.poses, false, 6, 1000);
    v.number("tolerance_mm", run.validation.tolerance_mm, false, 0.0, 100.0, true);
  });
}

/// Rules across sections (each names the key that has to change).
void cross_checks(const Config& c, bool has_plc, Issues& issues) {
  if (c.robot.rsi.port == 0 && !c.sim.krc.enabled) {
    issues.add("robot.rsi.port", "0 (ephemeral) is only valid with sim.krc.enabled");
  }
  if (c.robot.eki.port == 0 && !c.sim.krc.enabled) {
    issues.add("robot.eki.port", "0 (ephemeral) is only valid with sim.krc.enabled");
  }
  if (c.sim.krc.enabled && !is_loopback(c.robot.eki.host)) {
    issues.add("robot.eki.host",
               "must be a loopback address when sim.krc.enabled (the simulated "
               "KRC listens on loopback)");
  }
  if (c.tracker.link == "tcp" && c.tracker.port == 0 && !c.sim.tracker.enabled) {
    issues.add("tracker.port", "0 (ephemeral) is only valid with sim.tracker.enabled");
  }
  if (c.sim.tracker.enabled && c.tracker.link != "tcp") {
    issues.add("tracker.link", "the simulated tracker is reached over tcp");
  }
  if (has_plc && c.plc->port == 0 && !c.sim.plc.enabled) {
    issues.add("plc.modbus.port", "0 (ephemeral) is only valid with sim.plc.enabled");
  }
  if (c.sim.tracker.enabled && !c.sim.krc.enabled) {
    issues.add("sim.tracker.enabled",
               "the simulated tracker observes the simulated KRC: needs sim.krc.enabled");
  }
  if (c.sim.tracker.enabled) {
    // Every cube corner must be inside the simulated tracker's volume, or the cell cannot be
    // measured at all.
    const double h = c.cube.side_mm / 2.0;
    for (int k = 0; k < 8 && h > 0.0; ++k) {
      const std::array<double, 3> p_robot{c.cube.centre_robot_mm[0] + ((k & 1) ? h : -h),
                                          c.cube.centre_robot_mm[1] + ((k & 2) ? h : -h),
                                          c.cube.centre_robot_mm[2] + ((k & 4) ? h : -h)};
      const auto p = tracker_from_robot(c.sim.truth, p_robot);
      bool inside = true;
      for (std::size_t i = 0; i < 3; ++i) {
        inside = inside && p[i] >= c.sim.tracker.volume_min_mm[i] &&
                 p[i] <= c.sim.tracker.volume_max_mm[i];
      }
      if (!inside) {
        issues.add("sim.tracker.volume",
                   "the cube corner at robot [" + fmt_double(p_robot[0]) + ", " +
                       fmt_double(p_robot[1]) + ", " + fmt_double(p_robot[2]) +
                       "] mm is outside the volume (tracker [" + fmt_double(p[0]) + ", " +
                       fmt_double(p[1]) + ", " + fmt_double(p[2]) +
                       "] mm through sim.truth.T_tracker_robot)");
        break;
      }
    }
  }
  if (c.sim.plc.enabled && !has_plc) {
    issues.add("sim.plc.enabled", "a simulated PLC needs a plc section");
  }
  if (c.sim.plc.enabled && has_plc && c.plc->transport != "tcp") {
    issues.add("plc.modbus.transport", "the simulated PLC is reached over tcp");
  }
  if (c.sim.plc.enabled && has_plc && c.plc->transport == "tcp" && !is_loopback(c.plc->host)) {
    issues.add("plc.modbus.host",
               "must be a loopback address when sim.plc.enabled (the simulated PLC listens on "
               "loopback)");
  }
  if (!c.tool.tracker_tool.empty()) {
    bool found = false;
    for (const auto& t : c.tracker.tools) found = found || t.name == c.tool.tracker_tool;
    if (!found && !c.tracker.tools.empty()) {
      issues.add("tool.tracker_tool",
                 "names no entry of tracker.tools: \"" + c.tool.tracker_tool + "\"");
    }
  }
}

/// nlohmann::json keeps the last of duplicate keys silently; a config with a key given twice is
/// almost always an editing mistake, so the parse callback tracks the path and reports it.
class DuplicateKeyFinder {
 public:
  explicit DuplicateKeyFinder(Issues& issues) : issues_(issues) {}

  /// Deepest nesting of arrays/objects accepted (the document object is level 1). Printing a
  /// value (error messages, effective_json) recurses once per level.
  static constexpr int kMaxDepth = 64;

  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= kMaxDepth) {
      // Left out of the DOM; the parser reports no events for its contents or its end, so
      // frames_ stays balanced.
      if (!too_deep_)
        issues_.add(path(), "nested deeper than " + std::to_string(kMaxDepth) + " levels");
      too_deep_ = true;
      return false;
    }
    switch (event) {
      case json::parse_event_t::object_start:
        frames_.push_back({false, 0, {}, {}});
        break;
      case json::parse_event_t::array_start:
        frames_.push_back({true, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        auto& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) issues_.add(path(), "duplicate key");
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool is_array;
    std::size_t index;
    std::string key;
    std::set<std::string> keys;
  };
  void element_done() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
  }
  [[nodiscard]] std::string path() const {
    std::string p;
    for (const auto& f : frames_) {
      if (f.is_array) {
        p += "[" + std::to_string(f.index) + "]";
      } else {
        if (!p.empty()) p += ".";
        p += f.key;
      }
    }
    return p;
  }
  Issues& issues_;
  std::vector<Frame> frames_;
  bool too_deep_ = false;
};

std::pair<std::size_t, std::size_t> line_col(std::string_view text, std::size_t byte) {
  std::size_t line = 1;
  std::size_t col = 1;
  for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

}  // namespace

ConfigError::ConfigError(const std::string& source, std::vector<ConfigIssue> issues)
    : std::runtime_error([&] {
        std::string msg;
        for (const auto& i : issues) {
          msg +=
              source + ": " + (i.path.empty() ? std::string() : i.path + ": ") + i.message + "\n";
        }
        return msg;
      }()),
      issues_(std::move(issues)) {}

Config parse_config(std::string_view json_text, const std::string& source_name,
                    const fs::path& base_dir) {
  Issues issues;
  json doc;
  try {
    DuplicateKeyFinder dup(issues);
    doc = json::parse(json_text.begin(), json_text.end(),
                      [&dup](int depth, json::parse_event_t event, json& parsed) {
                        return dup(depth, event, parsed);
                      });
  } catch (const json::parse_error& e) {
    const auto [line, col] = line_col(json_text, e.byte);
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw ConfigError(source_name, {{"", "invalid JSON at line " + std::to_string(line) +
                                             ", column " + std::to_string(col) + ": " + what}});
  } catch (const json::exception& e) {
    // out_of_range for a number too large for a double (e.g. 1e999): no position is reported.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw ConfigError(source_name, {{"", "invalid JSON: " + what}});
  }
  if (!issues.list.empty()) throw ConfigError(source_name, std::move(issues.list));

  Config c;
  c.source = source_name;
  bool has_plc = false;
  {
    ObjectReader root(issues, doc, "");
    root.object("daemon", true, [&](ObjectReader& r) { read_daemon(r, c.daemon, base_dir); });
    root.object("robot", true, [&](ObjectReader& r) { read_robot(r, c.robot); });
    root.object("tracker", true, [&](ObjectReader& r) { read_tracker(r, c.tracker); });
    has_plc = root.object("plc", false, [&](ObjectReader& r) {
      c.plc.emplace();
      read_plc(r, *c.plc);
    });
    has_plc = has_plc && c.plc.has_value();
    root.object("cube", true, [&](ObjectReader& r) { read_cube(r, c.cube); });
    root.object("tool", true, [&](ObjectReader& r) { read_tool(r, c.tool); });
    read_test_plan(root, c.test_plan);
    root.object("sim", false, [&](ObjectReader& r) { read_sim(r, c.sim); });
    root.object("run", false, [&](ObjectReader& r) { read_run(r, c.run); });
    root.get("comment", false);  // free text, ignored
  }
  if (issues.list.empty()) cross_checks(c, has_plc, issues);
  if (!issues.list.empty()) throw ConfigError(source_name, std::move(issues.list));
  c.effective_json = doc.dump();
  return c;
}

Config load_config_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path.string(), {{"", "cannot open the file"}});
  std::ostringstream text;
  text << in.rdbuf();
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  return parse_config(text.str(), path.string(), fs::absolute(dir));
}

std::string_view embedded_default_config_text() { return detail::embedded_sim_json(); }

Config load_default_config() {
  return parse_config(embedded_default_config_text(), "<embedded sim.json>", fs::current_path());
}

void apply_overrides(Config& config, const ConfigOverrides& overrides) {
  auto doc = json::parse(config.effective_json);
  if (overrides.state_dir) {
    const fs::path old_state = config.daemon.state_dir;
    config.daemon.state_dir = fs::absolute(*overrides.state_dir).lexically_normal().string();
    if (config.daemon.socket_relative) {
      const fs::path rel = fs::path(config.daemon.socket_path).lexically_relative(old_state);
      config.daemon.socket_path = (fs::path(config.daemon.state_dir) / rel).string();
    }
  }
  if (overrides.socket_path) {
    config.daemon.socket_path = fs::absolute(*overrides.socket_path).lexically_normal().string();
    config.daemon.socket_relative = false;
  }
  // The same limit read_daemon() applies to the file's value (sun_path holds 108 bytes).
  if (config.daemon.socket_path.size() > 107) {
    throw ConfigError(config.source,
                      {{"daemon.socket", std::string(overrides.socket_path ? "(--socket) " : "") +
                                             "the resolved path " + config.daemon.socket_path +
                                             " is longer than 107 bytes"}});
  }
  if (overrides.time_scale) {
    const double ts = *overrides.time_scale;
    if (!(ts > 0.0 && ts <= 100.0)) {
      throw ConfigError(config.source,
                        {{"sim.time_scale", "(--time-scale) must be in (0, 100], got " +
                                                json(ts).dump()}});
    }
    if (!config.sim.krc.enabled && !config.sim.tracker.enabled) {
      throw ConfigError(config.source,
                        {{"sim.time_scale", "(--time-scale) needs a simulated KRC or tracker "
                                            "(sim.krc.enabled or sim.tracker.enabled)"}});
    }
    config.sim.time_scale = ts;
    doc["sim"]["time_scale"] = ts;
  }
  doc["daemon"]["state_dir"] = config.daemon.state_dir;
  doc["daemon"]["socket"] = config.daemon.socket_path;
  config.effective_json = doc.dump();
}

}  // namespace cellbench::daemon
