#include "cellbench/daemon/config_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cellbench/daemon/config_error.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::Config;
using cellbench::daemon::ConfigError;
using cellbench::daemon::ConfigIssue;
using nlohmann::json;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json sim_doc() { return json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json")); }

Config parse(const json& doc) {
  return cellbench::daemon::parse_config(doc.dump(), "t.json", "/base");
}

/// Parses and expects failure; returns the issues.
std::vector<ConfigIssue> issues_of_text(const std::string& text) {
  try {
    cellbench::daemon::parse_config(text, "t.json", "/base");
  } catch (const ConfigError& e) {
    return e.issues();
  }
  ADD_FAILURE() << "config was accepted: " << text;
  return {};
}
std::vector<ConfigIssue> issues_of(const json& doc) { return issues_of_text(doc.dump()); }

/// True if some issue has exactly `path` and a message containing `needle`.
bool has_issue(const std::vector<ConfigIssue>& issues, const std::string& path,
               const std::string& needle) {
  for (const auto& i : issues) {
    if (i.path == path && i.message.find(needle) != std::string::npos) return true;
  }
  return false;
}

std::string dump(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& i : issues) s += i.path + ": " + i.message + "\n";
  return s;
}

TEST(ConfigLoader, ShippedFilesAreValid) {
  const Config sim =
      cellbench::daemon::load_config_file(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json");
  EXPECT_TRUE(sim.sim.krc.enabled);
  EXPECT_TRUE(sim.sim.tracker.enabled);
  EXPECT_EQ(sim.robot.rsi.port, 0);
  EXPECT_EQ(sim.tracker.tools.size(), 2U);
  EXPECT_EQ(sim.tool.tracker_tool, "tcp_marker");
  ASSERT_TRUE(sim.plc);
  EXPECT_TRUE(sim.sim.plc.enabled);
  EXPECT_EQ(sim.plc->port, 0);
  EXPECT_TRUE(fs::path(sim.daemon.socket_path).is_absolute());
  EXPECT_EQ(fs::path(sim.daemon.socket_path).parent_path(), fs::path(sim.daemon.state_dir));

  const Config cell =
      cellbench::daemon::load_config_file(fs::path(CELLBENCH_CONFIG_DIR) / "cell.example.json");
  ASSERT_TRUE(cell.daemon.tcp);
  EXPECT_EQ(cell.daemon.tcp->port, 7420);
  ASSERT_TRUE(cell.plc);
  EXPECT_EQ(cell.plc->host, "192.168.1.30");
  EXPECT_EQ(cell.plc->transport, "tcp");
  EXPECT_EQ(cell.plc->estop_healthy.address, 1);
  EXPECT_EQ(cell.plc->alarm.address, 1);
  EXPECT_EQ(cell.robot.eki.port, 54600);
  EXPECT_EQ(cell.daemon.socket_path, "/run/cellbench/cellbench.sock");
  EXPECT_EQ(cell.test_plan.size(), 6U);
  EXPECT_EQ(cell.test_plan[1].velocity_percent, 50.0);
  EXPECT_DOUBLE_EQ(cell.cube.side_mm, 600.0);
  EXPECT_FALSE(cell.sim.krc.enabled);
}

TEST(ConfigLoader, EmbeddedDefaultIsSimJson) {
  EXPECT_EQ(json::parse(cellbench::daemon::embedded_default_config_text()), sim_doc());
  const Config c = cellbench::daemon::load_default_config();
  EXPECT_EQ(c.source, "<embedded sim.json>");
}

TEST(ConfigLoader, RelativePathsAndOverrides) {
  json doc = sim_doc();
  doc["daemon"]["state_dir"] = "state";
  Config c = parse(doc);
  EXPECT_EQ(c.daemon.state_dir, "/base/state");
  EXPECT_EQ(c.daemon.socket_path, "/base/state/cellbench.sock");
  cellbench::daemon::apply_overrides(c, {std::string("/tmp/other"), std::nullopt, std::nullopt});
  EXPECT_EQ(c.daemon.state_dir, "/tmp/other");
  EXPECT_EQ(c.daemon.socket_path, "/tmp/other/cellbench.sock");
  cellbench::daemon::apply_overrides(c, {std::nullopt, std::string("/tmp/x.sock"), std::nullopt});
  EXPECT_EQ(c.daemon.socket_path, "/tmp/x.sock");
  const auto eff = json::parse(c.effective_json);
  EXPECT_EQ(eff["daemon"]["socket"], "/tmp/x.sock");
  EXPECT_EQ(eff["daemon"]["state_dir"], "/tmp/other");
}

TEST(ConfigLoader, TimeScaleOverride) {
  Config c = parse(sim_doc());
  EXPECT_DOUBLE_EQ(c.sim.time_scale, 1.0);
  cellbench::daemon::apply_overrides(c, {std::nullopt, std::nullopt, 8.0});
  EXPECT_DOUBLE_EQ(c.sim.time_scale, 8.0);
  EXPECT_DOUBLE_EQ(json::parse(c.effective_json)["sim"]["time_scale"].get<double>(), 8.0);
  EXPECT_THROW(cellbench::daemon::apply_overrides(c, {std::nullopt, std::nullopt, 0.0}),
               cellbench::daemon::ConfigError);
  EXPECT_THROW(cellbench::daemon::apply_overrides(c, {std::nullopt, std::nullopt, 101.0}),
               cellbench::daemon::ConfigError);
  Config h =
      cellbench::daemon::load_config_file(fs::path(CELLBENCH_CONFIG_DIR) / "cell.example.json");
  try {
    cellbench::daemon::apply_overrides(h, {std::nullopt, std::nullopt, 4.0});
    ADD_FAILURE() << "a time scale without a simulated device was accepted";
  } catch (const cellbench::daemon::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.time_scale"), std::string::npos) << e.what();
  }
}

TEST(ConfigLoader, InvalidJsonNamesLineAndColumn) {
  const auto issues = issues_of_text("{\n  \"daemon\": {\n    \"state_dir\": \"x\",,\n  }\n}");
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_NE(issues[0].message.find("invalid JSON at line 3, column"), std::string::npos)
      << issues[0].message;
}

// Found by tests/fuzz/fuzz_config: a number too large for a double made nlohmann::json throw
// out_of_range (not parse_error), which escaped parse_config instead of becoming a ConfigError.
TEST(ConfigLoader, NumberOverflowIsAConfigError) {
  std::string text = read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json");
  const auto at = text.find('{');
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 1, "\"x\": 9001e999,");
  const auto issues = issues_of_text(text);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_NE(issues[0].message.find("invalid JSON: number overflow parsing '9001e999'"),
            std::string::npos)
      << issues[0].message;
  EXPECT_EQ(issues_of_text("[1e400]").size(), 1U);
}

// Found while writing tests/fuzz/fuzz_config and reproduced with it: printing a deeply nested
// value (the "expected an object, got ..." message, or effective_json when the value sits under the
// free-text "comment") recursed once per level and overflowed the stack.
TEST(ConfigLoader, DeepNestingIsAConfigError) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  auto doc = sim_doc();
  doc["comment"] = "placeholder";
  std::string text = doc.dump();
  text.replace(text.find("\"placeholder\""), 13, deep);
  for (const std::string& t : {text, "{\"daemon\": " + deep + "}"}) {
    const auto issues = issues_of_text(t);
    ASSERT_EQ(issues.size(), 1U) << dump(issues);
    EXPECT_NE(issues[0].message.find("nested deeper than 64 levels"), std::string::npos)
        << issues[0].message;
  }
  // 64 levels (the document is level 1) are fine under "comment".
  doc["comment"] = json::array();
  json* inner = &doc["comment"];
  for (int level = 3; level <= 64; ++level) {
    inner->push_back(json::array());
    inner = &(*inner)[0];
  }
  EXPECT_NO_THROW(parse(doc));
}

TEST(ConfigLoader, DuplicateKeysAreRejectedWithTheirPath) {
  const std::string text = sim_doc().dump();
  // Insert a second "port" into robot.rsi and a duplicate inside tracker.tools[1].
  json doc = sim_doc();
  std::string s = doc.dump();
  const auto pos = s.find("\"rsi\":{");
  ASSERT_NE(pos, std::string::npos);
  s.insert(pos + 7, "\"port\":1,");
  const auto tpos = s.find("\"name\":\"reference\"");
  ASSERT_NE(tpos, std::string::npos);
  s.insert(tpos, "\"name\":\"r\",");
  const auto issues = issues_of_text(s);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.port", "duplicate key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tracker.tools[1].name", "duplicate key")) << dump(issues);
  EXPECT_NE(text, s);
}

TEST(ConfigLoader, UnknownKeysRejectedAtEveryLevel) {
  json doc = sim_doc();
  doc["extra"] = 1;
  doc["robot"]["rsi"]["prot"] = 49152;
  doc["tracker"]["tools"][0]["colour"] = "red";
  doc["sim"]["krc"]["speed"] = 2;
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "extra", "unknown key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.prot", "unknown key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tracker.tools[0].colour", "unknown key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.krc.speed", "unknown key")) << dump(issues);
  EXPECT_EQ(issues.size(), 4U) << dump(issues);
}

TEST(ConfigLoader, MissingRequiredKeys) {
  json doc = sim_doc();
  doc["robot"]["rsi"].erase("port");
  doc.erase("cube");
  doc["tool"].erase("tracker_tool");
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.port", "required key is missing")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "cube", "required key is missing")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tool.tracker_tool", "required key is missing")) << dump(issues);
}

TEST(ConfigLoader, WrongTypes) {
  json doc = sim_doc();
  doc["robot"]["rsi"]["port"] = "49152";
  doc["robot"]["rsi"]["cycle_ms"] = 4.5;
  doc["tracker"]["tools"] = json::object();
  doc["sim"]["krc"]["enabled"] = 1;
  doc["cube"]["centre_robot_mm"] = json::array({1, 2});
  doc["tool"]["p_flange_tool_mm"] = json::array({0, "z", 1});
  doc["daemon"] = json::array();
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.port", "got a string \"49152\"")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.cycle_ms", "got a number 4.5")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tracker.tools", "expected an array")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.krc.enabled", "expected true or false")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "cube.centre_robot_mm", "array of 3 numbers")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tool.p_flange_tool_mm[1]", "got a string")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "daemon", "expected an object")) << dump(issues);
}

TEST(ConfigLoader, OutOfRangeAndBadChoices) {
  json doc = sim_doc();
  doc["robot"]["rsi"]["port"] = 70000;
  doc["robot"]["rsi"]["cycle_ms"] = 8;
  doc["robot"]["rsi"]["correction"]["type"] = "polar";
  doc["robot"]["rsi"]["correction"]["tag"] = "R Korr";
  doc["tracker"]["frame_rate_hz"] = 0;
  doc["tracker"]["protocol"] = "igtl";
  doc["tracker"]["tools"][1]["port_handle"] = "XYZ";
  doc["cube"]["side_mm"] = -5;
  doc["cube"]["plane"] = "C1-C2-C3-C4";
  doc["cube"]["fraction"] = 0.7;
  doc["test_plan"][0]["test"] = "speed";
  doc["test_plan"][1]["cycles"] = 0;
  doc["sim"]["time_scale"] = 0;
  doc["daemon"]["log"]["level"] = "loud";
  doc["daemon"]["sample_batch_interval_ms"] = 500;
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.port", "0..65535, got 70000")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.cycle_ms", "expected 4 (#IPO_FAST) or 12"))
      << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.rsi.correction.type", "one of cartesian, joint"));
  EXPECT_TRUE(has_issue(issues, "robot.rsi.correction.tag", "XML element name"));
  EXPECT_TRUE(has_issue(issues, "tracker.frame_rate_hz", "[1, 1000]")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tracker.protocol", "got \"igtl\""));
  EXPECT_TRUE(has_issue(issues, "tracker.tools[1].port_handle", "two hex digits"));
  EXPECT_TRUE(has_issue(issues, "cube.side_mm", "(0, 10000]")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "cube.plane", "C1-C2-C7-C8"));
  EXPECT_TRUE(has_issue(issues, "cube.fraction", "got 0.7"));
  EXPECT_TRUE(has_issue(issues, "test_plan[0].test", "got \"speed\""));
  EXPECT_TRUE(has_issue(issues, "test_plan[1].cycles", "got 0"));
  EXPECT_TRUE(has_issue(issues, "sim.time_scale", "got 0"));
  EXPECT_TRUE(has_issue(issues, "daemon.log.level", "got \"loud\""));
  EXPECT_TRUE(has_issue(issues, "daemon.sample_batch_interval_ms", "10..200"));
  EXPECT_EQ(issues.size(), 15U) << dump(issues);
}

TEST(ConfigLoader, LinkSpecificKeys) {
  json doc = sim_doc();
  doc["tracker"]["link"] = "serial";
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "tracker.device", "required key is missing")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tracker.host", "only valid with link \"tcp\"")) << dump(issues);

  json serial = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "cell.example.json"));
  serial["tracker"] = {{"link", "serial"},
                       {"device", "/dev/ttyUSB0"},
                       {"baud", 115200},
                       {"tools", {{{"name", "tcp_marker"}, {"port_handle", "01"}}}}};
  const Config c = parse(serial);
  EXPECT_EQ(c.tracker.device, "/dev/ttyUSB0");
  serial["tracker"]["baud"] = 100000;
  EXPECT_TRUE(has_issue(issues_of(serial), "tracker.baud", "NDI rates"));
}

TEST(ConfigLoader, CrossSectionRules) {
  json doc = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "cell.example.json"));
  doc["robot"]["rsi"]["port"] = 0;
  doc["tool"]["tracker_tool"] = "nope";
  doc["daemon"]["tcp"]["bind"] = "0.0.0.0";
  doc["daemon"]["tcp"]["token"] = "short";
  doc["tracker"]["tools"][1]["name"] = "tcp_marker";
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "daemon.tcp.bind", "loopback")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "daemon.tcp.token", "at least 16")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "tracker.tools[1].name", "duplicate tool name")) << dump(issues);

  json cross = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "cell.example.json"));
  cross["robot"]["rsi"]["port"] = 0;
  cross["tool"]["tracker_tool"] = "nope";
  cross["sim"] = {{"plc", {{"enabled", true}}}};
  cross.erase("plc");
  const auto ci = issues_of(cross);
  EXPECT_TRUE(has_issue(ci, "robot.rsi.port", "only valid with sim.krc.enabled")) << dump(ci);
  EXPECT_TRUE(has_issue(ci, "tool.tracker_tool", "names no entry of tracker.tools")) << dump(ci);
  EXPECT_TRUE(has_issue(ci, "sim.plc.enabled", "needs a plc section")) << dump(ci);

  json sim = sim_doc();
  sim["robot"]["eki"]["host"] = "192.168.1.147";
  EXPECT_TRUE(has_issue(issues_of(sim), "robot.eki.host", "loopback"));
}

TEST(ConfigLoader, DeviceLayerKeysAreReadWithTheirDefaults) {
  const Config sim = parse(sim_doc());
  EXPECT_EQ(sim.robot.eki.tool, 1);
  EXPECT_EQ(sim.robot.eki.base, 0);
  EXPECT_DOUBLE_EQ(sim.robot.limits.z_mm[1], 2000.0);
  EXPECT_TRUE(sim.sim.krc.imperfections.enabled);
  EXPECT_EQ(sim.sim.krc.rsi_timeout_cycles, 50);
  EXPECT_DOUBLE_EQ(sim.sim.tracker.noise_mm, 0.01);
  EXPECT_DOUBLE_EQ(sim.sim.truth.marker_offset_error_mm[2], 0.5);
  double n2 = 0.0;
  for (const double c : sim.sim.truth.q_tracker_robot) n2 += c * c;
  EXPECT_NEAR(n2, 1.0, 1e-12) << "the quaternion is normalised on reading";

  json doc = sim_doc();
  doc["robot"].erase("limits");
  doc["robot"]["eki"].erase("tool");
  doc["sim"]["krc"].erase("imperfections");
  doc["sim"].erase("truth");
  doc["sim"]["tracker"] = {{"enabled", true}};
  // The default truth (tracker 1.8 m along its -z from the robot base) does not see the cube.
  doc["cube"]["centre_robot_mm"] = {0.0, 0.0, 0.0};
  doc["cube"]["side_mm"] = 200.0;
  const Config d = parse(doc);
  EXPECT_EQ(d.robot.eki.tool, 1);
  EXPECT_DOUBLE_EQ(d.robot.limits.x_mm[0], -1700.0);
  EXPECT_DOUBLE_EQ(d.sim.krc.imperfections.joint_offset_sigma_deg, 0.03);
  EXPECT_DOUBLE_EQ(d.sim.truth.q_tracker_robot[0], 1.0);
  EXPECT_DOUBLE_EQ(d.sim.tracker.volume_min_mm[2], -3000.0);

  doc["sim"]["krc"]["imperfections"] = {{"enabled", false}};
  EXPECT_FALSE(parse(doc).sim.krc.imperfections.enabled);
}

TEST(ConfigLoader, DeviceLayerKeysAreValidated) {
  json doc = sim_doc();
  doc["robot"]["eki"]["tool"] = 17;
  doc["robot"]["eki"]["base"] = "0";
  doc["robot"]["limits"]["x_mm"] = {500.0, 400.0};
  doc["robot"]["limits"]["y_mm"] = {1.0};
  doc["robot"]["limits"]["max_lin_velocity_mm_s"] = 0;
  doc["robot"]["limits"]["speed"] = 1;
  doc["sim"]["krc"]["imperfections"]["backlash_deg"] = -0.1;
  doc["sim"]["krc"]["imperfections"]["servo_damping"] = 0;
  doc["sim"]["krc"]["imperfections"]["wobble"] = 1;
  doc["sim"]["krc"]["rsi_timeout_cycles"] = 0;
  doc["sim"]["tracker"]["noise_mm"] = -1;
  doc["sim"]["tracker"]["volume"]["max_mm"] = {1000, -2000, -500};
  doc["sim"]["truth"]["T_tracker_robot"]["q"] = {1.0, 0.5, 0.0, 0.0};
  doc["sim"]["truth"]["marker_offset_error_mm"] = {0.0, 0.0};
  doc["sim"]["plc"]["noise_mm"] = 0.1;
  const auto issues = issues_of(doc);
  EXPECT_TRUE(has_issue(issues, "robot.eki.tool", "0..16")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.eki.base", "expected an integer")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.limits.x_mm", "min must be less than max")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.limits.y_mm", "[min, max]")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.limits.max_lin_velocity_mm_s", "(0")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "robot.limits.speed", "unknown key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.krc.imperfections.backlash_deg", "[0, 0.1]")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.krc.imperfections.servo_damping", "(0, 2]")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.krc.imperfections.wobble", "unknown key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.krc.rsi_timeout_cycles", "1..1000000")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.tracker.noise_mm", "[0, 10]")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.tracker.volume.max_mm", "must exceed min_mm")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.truth.T_tracker_robot.q", "unit quaternion")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.truth.marker_offset_error_mm", "3 numbers")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "sim.plc.noise_mm", "unknown key")) << dump(issues);

  // Across sections: the simulated tracker needs the simulated KRC, and must see the cube.
  json cross = sim_doc();
  cross["sim"]["krc"]["enabled"] = false;
  cross["robot"]["rsi"]["port"] = 49152;
  cross["robot"]["eki"]["port"] = 54600;
  EXPECT_TRUE(has_issue(issues_of(cross), "sim.tracker.enabled", "needs sim.krc.enabled"));
  json far = sim_doc();
  far["sim"]["truth"]["T_tracker_robot"]["t_mm"] = {0.0, 0.0, 0.0};
  const auto fi = issues_of(far);
  EXPECT_TRUE(has_issue(fi, "sim.tracker.volume", "outside the volume")) << dump(fi);
}

TEST(ConfigLoader, PlcSection) {
  json doc = sim_doc();
  doc["plc"] =
      json::parse(R"({"modbus": {"transport": "rtu", "device": "/dev/ttyUSB1", "baud": 38400,
      "parity": "N", "stop_bits": 2, "unit_id": 3},
    "poll_ms": 20, "reconnect_ms": {"min": 50, "max": 800},
    "inputs": {"door_closed": {"table": "coil", "address": 7, "active_low": true},
               "robot_ready": {"enabled": false}},
    "outputs": {"alarm": {"enabled": false}}})");
  doc["sim"]["plc"]["enabled"] = false;
  const Config c = parse(doc);
  ASSERT_TRUE(c.plc);
  EXPECT_EQ(c.plc->transport, "rtu");
  EXPECT_EQ(c.plc->device, "/dev/ttyUSB1");
  EXPECT_EQ(c.plc->baud, 38400);
  EXPECT_EQ(c.plc->parity, "N");
  EXPECT_EQ(c.plc->stop_bits, 2);
  EXPECT_EQ(c.plc->reconnect_max_ms, 800);
  EXPECT_EQ(c.plc->door_closed.table, "coil");
  EXPECT_EQ(c.plc->door_closed.address, 7);
  EXPECT_TRUE(c.plc->door_closed.active_low);
  EXPECT_TRUE(c.plc->estop_healthy.enabled);
  EXPECT_EQ(c.plc->estop_healthy.address, 1);
  EXPECT_FALSE(c.plc->robot_ready.enabled);
  EXPECT_FALSE(c.plc->alarm.enabled);
  EXPECT_TRUE(c.plc->test_running.enabled);

  json bad = sim_doc();
  bad["plc"]["modbus"]["device"] = "/dev/ttyS0";
  bad["plc"]["inputs"] = {{"estop_healthy", {{"address", 0}}}, {"door", {{"address", 4}}}};
  bad["plc"]["outputs"] = {{"alarm", {{"address", 0}}}};
  bad["plc"]["reconnect_ms"] = {{"min", 500}, {"max", 100}};
  const auto issues = issues_of(bad);
  EXPECT_TRUE(has_issue(issues, "plc.modbus.device", "only valid with transport \"rtu\""))
      << dump(issues);
  EXPECT_TRUE(has_issue(issues, "plc.inputs.estop_healthy.address", "another input uses"))
      << dump(issues);
  EXPECT_TRUE(has_issue(issues, "plc.inputs.door", "unknown key")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "plc.outputs.alarm.address", "test_running")) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "plc.reconnect_ms.max", "at least min")) << dump(issues);

  json remote = sim_doc();
  remote["plc"]["modbus"]["host"] = "192.168.1.30";
  EXPECT_TRUE(has_issue(issues_of(remote), "plc.modbus.host", "loopback"));
  json rtu_sim = sim_doc();
  rtu_sim["plc"]["modbus"] = {{"transport", "rtu"}, {"device", "/dev/ttyUSB0"}};
  EXPECT_TRUE(has_issue(issues_of(rtu_sim), "plc.modbus.transport", "over tcp"));

  json debug = sim_doc();
  debug["daemon"]["debug"] = {{"allow_stall", true}};
  EXPECT_TRUE(parse(debug).daemon.debug.allow_stall);
  EXPECT_FALSE(parse(sim_doc()).daemon.debug.allow_stall);
}

TEST(ConfigLoader, ErrorTextNamesSourceAndPath) {
  json doc = sim_doc();
  doc["robot"]["rsi"]["port"] = -1;
  try {
    parse(doc);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json: robot.rsi.port: expected an integer in 0..65535, "
                                         "got -1\n"),
              std::string::npos)
        << e.what();
  }
}

TEST(ConfigLoader, MissingFile) {
  EXPECT_THROW(cellbench::daemon::load_config_file("/nonexistent/cellbench.json"), ConfigError);
}

}  // namespace
