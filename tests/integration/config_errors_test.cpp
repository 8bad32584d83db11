// cellbenchd started (not --check) on configs with errors, as a service manager would start it:
// exit status 78 (EX_CONFIG), every problem on stderr as "FILE: KEY.PATH: problem", nothing
// created. tests/daemon/cellbenchd_process_test.cpp covers --check and the robot/tracker/cube
// keys, invalid JSON and a missing file; these are the sim, daemon, test_plan and cross-section
// keys, and the command-line overrides.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/test/run_process.hpp"
#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

namespace fs = std::filesystem;

struct Started {
  std::optional<int> status;
  std::string log;
};

/// Starts cellbenchd on `config` in a fresh directory and waits for its exit.
class ConfigErrors : public ::testing::Test {
 protected:
  Started start(const json& config, const std::vector<std::string>& extra = {}) {
    h_ = std::make_unique<Harness>(config, "cfg");
    h_->daemon.start(extra);
    Started s;
    s.status = h_->daemon.wait_exit(60s);
    s.log = h_->daemon.log();
    return s;
  }
  /// "cellbenchd.json: KEY: " as the daemon prints it for the harness's config file.
  std::string prefix(const std::string& key) const { return h_->daemon.config_path() + ": " + key; }
  void expect_nothing_created() const {
    EXPECT_FALSE(fs::exists(h_->daemon.state_dir())) << "state dir created by a bad config";
    EXPECT_FALSE(fs::exists(h_->daemon.socket_path())) << "socket created by a bad config";
  }
  std::unique_ptr<Harness> h_;
};

TEST_F(ConfigErrors, EveryErrorOfTheSimDaemonAndTestPlanKeysIsNamed) {
  json doc = sim_config();
  doc["sim"]["time_scale"] = 0;
  doc["sim"]["krc"]["seed"] = -1;
  doc["sim"]["tracker"]["enabled"] = "yes";
  doc["sim"]["tracker"]["bogus"] = 1;
  doc["daemon"]["sample_batch_interval_ms"] = 500;
  doc["daemon"]["max_clients"] = 0;
  doc["test_plan"][1]["test"] = "yoga";
  doc["test_plan"][0]["cycles"] = "thirty";
  const auto s = start(doc);
  ASSERT_TRUE(s.status) << "cellbenchd kept running on a bad config:\n" << s.log;
  EXPECT_EQ(*s.status, 78) << s.log;
  for (const std::string key :
       {"sim.time_scale: ", "sim.krc.seed: ", "sim.tracker.enabled: ",
        "sim.tracker.bogus: unknown key", "daemon.sample_batch_interval_ms: ",
        "daemon.max_clients: ", "test_plan[1].test: ", "test_plan[0].cycles: "}) {
    EXPECT_NE(s.log.find(prefix(key)), std::string::npos) << "missing '" << key << "' in:\n"
                                                          << s.log;
  }
  EXPECT_NE(s.log.find("8 configuration error(s)"), std::string::npos) << s.log;
  expect_nothing_created();
}

TEST_F(ConfigErrors, CrossSectionRulesNameTheKeyToChange) {
  json doc = sim_config();
  doc["tool"]["tracker_tool"] = "no_such_marker";
  doc["sim"]["tracker"]["enabled"] = false;  // the tracker port 0 is then no longer allowed
  const auto s = start(doc);
  ASSERT_TRUE(s.status) << s.log;
  EXPECT_EQ(*s.status, 78) << s.log;
  EXPECT_NE(s.log.find(prefix("tool.tracker_tool: ")), std::string::npos) << s.log;
  EXPECT_NE(s.log.find("no_such_marker"), std::string::npos) << s.log;
  EXPECT_NE(s.log.find(prefix("tracker.port: ")), std::string::npos) << s.log;
  expect_nothing_created();
}

TEST_F(ConfigErrors, ADuplicateKeyInTheSimSectionIsNamed) {
  // Written by hand: a JSON library would drop the duplicate.
  json doc = sim_config();
  h_ = std::make_unique<Harness>(doc, "cfg");
  doc.erase("sim");
  doc["daemon"]["state_dir"] = h_->daemon.state_dir();
  doc["daemon"]["socket"] = h_->daemon.socket_path();
  std::string text = doc.dump(2);
  text.insert(text.rfind('}'),
              ",\n  \"sim\": {\"krc\": {\"enabled\": true, \"enabled\": true}, "
              "\"tracker\": {\"enabled\": true}, \"time_scale\": \"fast\"}\n");
  {
    std::ofstream out(h_->daemon.config_path());
    out << text;
  }
  h_->daemon.start();
  const auto status = h_->daemon.wait_exit(60s);
  const std::string log = h_->daemon.log();
  ASSERT_TRUE(status) << log;
  EXPECT_EQ(*status, 78) << log;
  EXPECT_NE(log.find(prefix("sim.krc.enabled: ")), std::string::npos) << log;
  EXPECT_NE(log.find("duplicate"), std::string::npos) << log;
  // (Duplicates are found in a pass of their own; the daemon stops after it, so the mistyped
  // time_scale is reported once the duplicate is gone.)
  expect_nothing_created();
}

TEST_F(ConfigErrors, ATooLongSocketOverrideIsAConfigError) {
  // The file's own value is checked when it is read; --socket must be checked the same way
  // (before: the bind failed later with "File name too long" and exit 69, naming no key).
  h_ = std::make_unique<Harness>(sim_config(), "cfg");
  const std::string long_socket = (h_->tmp.path() / (std::string(120, 's') + ".sock")).string();
  const auto r =
      test::run_process({kDaemonBinary, "--config", h_->daemon.config_path(), "--state-dir",
                         h_->daemon.state_dir(), "--socket", long_socket});
  EXPECT_EQ(r.exit_code, 78) << r.err;
  EXPECT_NE(r.err.find(prefix("daemon.socket: ")), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("longer than 107 bytes"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(h_->daemon.state_dir()));
}

TEST_F(ConfigErrors, AGoodConfigStartsAfterABadOne) {
  // A refused start leaves nothing behind that would stop the corrected config from starting.
  json bad = sim_config();
  bad["sim"]["time_scale"] = -2;
  auto s = start(bad);
  ASSERT_TRUE(s.status);
  ASSERT_EQ(*s.status, 78) << s.log;
  {
    std::ofstream out(h_->daemon.config_path());
    out << sim_config().dump(2);
  }
  h_->daemon.start();
  auto rpc = h_->daemon.connect();
  const json st = rpc->result("status");
  EXPECT_EQ(st["state_dir"], h_->daemon.state_dir());
  EXPECT_EQ(st["config"], h_->daemon.config_path());
  EXPECT_EQ(h_->daemon.terminate(), std::optional<int>(0));
}

}  // namespace
}  // namespace cellbench::integration
