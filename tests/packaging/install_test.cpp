// `cmake --install` into a temporary prefix puts every file in place with prefix-relative paths in
// the unit, the installed daemon validates the installed example configuration, and
// `systemd-analyze verify` accepts the installed unit (skipped when the tool is missing).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::test::run_process;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `name` on PATH, or "" when it is not there.
std::string find_program(const std::string& name) {
  const char* path = std::getenv("PATH");  // NOLINT(concurrency-mt-unsafe): test setup
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path p = fs::path(dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

class InstallRules : public ::testing::Test {
 protected:
  InstallRules() : dir_("cb_install") {}
  void install() {
    prefix_ = dir_.path() / "prefix";
    const auto r = run_process(
        {CELLBENCH_CMAKE, "--install", CELLBENCH_BUILD_DIR, "--prefix", prefix_.string()});
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  }
  cellbench::test::TempDir dir_;
  fs::path prefix_;
};

TEST_F(InstallRules, TempPrefixHasEverything) {
  ASSERT_NO_FATAL_FAILURE(install());
  for (const char* f : {"bin/cellbenchd", "bin/cellbench", "bin/cellbench-sim"}) {
    EXPECT_TRUE(fs::is_regular_file(prefix_ / f)) << f;
    EXPECT_EQ(::access((prefix_ / f).c_str(), X_OK), 0) << f;
  }
  for (const char* f : {"lib/systemd/system/cellbenchd.service", "lib/sysusers.d/cellbench.conf",
                        "lib/tmpfiles.d/cellbench.conf", "etc/cellbench/cell.example.json",
                        "etc/cellbench/sim.json", "share/cellbench/krc/cellbench.src",
                        "share/cellbench/krc/cellbench.dat", "share/cellbench/krc/CellbenchEki.xml",
                        "share/cellbench/krc/cellbench_rsi_ethernet.xml",
                        "share/cellbench/krc/INSTALL.md", "share/doc/cellbench/README.md",
                        "share/doc/cellbench/deployment.md", "share/doc/cellbench/config.md"}) {
    EXPECT_TRUE(fs::is_regular_file(prefix_ / f)) << f;
  }
  const std::string unit = read_text(prefix_ / "lib/systemd/system/cellbenchd.service");
  EXPECT_NE(unit.find("ExecStart=" + (prefix_ / "bin/cellbenchd").string() + " --config " +
                      (prefix_ / "etc/cellbench/cellbenchd.json").string()),
            std::string::npos)
      << unit;
  for (const char* key :
       {"Type=notify", "WatchdogSec=", "Restart=on-failure", "RestartPreventExitStatus=78",
        "User=cellbench", "SupplementaryGroups=dialout", "StateDirectory=cellbench",
        "RuntimeDirectory=cellbench", "LimitRTPRIO=", "LimitMEMLOCK=", "ProtectSystem=strict",
        "NoNewPrivileges=yes"}) {
    EXPECT_NE(unit.find(std::string("\n") + key), std::string::npos) << key;
  }
  EXPECT_NE(read_text(prefix_ / "lib/sysusers.d/cellbench.conf").find("u cellbench "),
            std::string::npos);
  // The installed daemon accepts the installed example configuration.
  const auto check =
      run_process({(prefix_ / "bin/cellbenchd").string(), "--config",
                   (prefix_ / "etc/cellbench/cell.example.json").string(), "--check"});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("configuration OK"), std::string::npos) << check.out;
}

TEST_F(InstallRules, SystemdAnalyzeVerifiesTheInstalledUnit) {
  const std::string analyze = find_program("systemd-analyze");
  if (analyze.empty()) GTEST_SKIP() << "systemd-analyze is not installed (package systemd)";
  ASSERT_NO_FATAL_FAILURE(install());
  const auto unit = prefix_ / "lib/systemd/system/cellbenchd.service";
  const auto r = run_process({analyze, "verify", unit.string()});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "") << "systemd-analyze warns about the unit";
  // And it does check: a unit with an unknown key is reported.
  const std::string bad =
      dir_.write("bad.service", read_text(unit) + "\n[Service]\nNoSuchSetting=1\n");
  const auto rb = run_process({analyze, "verify", bad});
  EXPECT_NE(rb.err.find("NoSuchSetting"), std::string::npos) << rb.err;
}

}  // namespace
