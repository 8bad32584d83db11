// `cpack -G DEB` builds the Debian package; dpkg-deb shows it holds the binaries, the unit,
// sysusers/tmpfiles, the example configuration in /etc/cellbench, the KRC files in
// /usr/share/cellbench, the maintainer scripts, and declares its dependencies. Slow: label package.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::test::run_process;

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

TEST(DebianPackage, CpackBuildsItWithEverythingInPlace) {
  const std::string dpkg_deb = find_program("dpkg-deb");
  if (dpkg_deb.empty()) GTEST_SKIP() << "dpkg-deb is not installed (package dpkg)";
  cellbench::test::TempDir dir("cb_deb");
  const auto r = run_process({CELLBENCH_CPACK, "-G", "DEB", "--config",
                              std::string(CELLBENCH_BUILD_DIR) + "/CPackConfig.cmake", "-B",
                              dir.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  fs::path deb;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    if (e.path().extension() == ".deb") deb = e.path();
  }
  ASSERT_FALSE(deb.empty()) << r.out;
  EXPECT_EQ(deb.filename().string().rfind(std::string("cellbench_") + CELLBENCH_VERSION + "_", 0),
            0U)
      << deb;

  const auto contents = run_process({dpkg_deb, "--contents", deb.string()});
  ASSERT_EQ(contents.exit_code, 0) << contents.err;
  for (const char* f :
       {"./usr/bin/cellbenchd", "./usr/bin/cellbench", "./usr/bin/cellbench-sim",
        "./usr/lib/systemd/system/cellbenchd.service", "./usr/lib/sysusers.d/cellbench.conf",
        "./usr/lib/tmpfiles.d/cellbench.conf", "./etc/cellbench/cell.example.json",
        "./usr/share/cellbench/krc/cellbench.src", "./usr/share/cellbench/krc/cellbench.dat",
        "./usr/share/cellbench/krc/CellbenchEki.xml",
        "./usr/share/cellbench/krc/cellbench_rsi_ethernet.xml",
        "./usr/share/doc/cellbench/deployment.md"}) {
    EXPECT_NE(contents.out.find(std::string(" ") + f + "\n"), std::string::npos) << f;
  }
  EXPECT_EQ(contents.out.find("./usr/etc"), std::string::npos) << "configuration belongs in /etc";

  const auto depends = run_process({dpkg_deb, "--field", deb.string(), "Depends"});
  ASSERT_EQ(depends.exit_code, 0) << depends.err;
  for (const char* dep : {"systemd", "libmodbus5", "libsystemd0", "libsqlite3-0", "libstdc++6"}) {
    EXPECT_NE(depends.out.find(dep), std::string::npos) << dep << " in " << depends.out;
  }

  const auto control = run_process({dpkg_deb, "--info", deb.string()});
  ASSERT_EQ(control.exit_code, 0) << control.err;
  for (const char* f : {"postinst", "prerm", "postrm", "conffiles"}) {
    EXPECT_NE(control.out.find(f), std::string::npos) << f << "\n" << control.out;
  }
  const auto unpack = run_process({dpkg_deb, "-x", deb.string(), (dir.path() / "root").string()});
  ASSERT_EQ(unpack.exit_code, 0) << unpack.err;
  const auto unit = dir.path() / "root/usr/lib/systemd/system/cellbenchd.service";
  const auto grep = run_process({"/bin/grep", "^ExecStart=", unit.string()});
  EXPECT_NE(grep.out.find("ExecStart=/usr/bin/cellbenchd --config /etc/cellbench/cellbenchd.json"),
            std::string::npos)
      << grep.out;
  const auto postinst = run_process({dpkg_deb, "--info", deb.string(), "postinst"});
  EXPECT_NE(postinst.out.find("systemd-sysusers cellbench.conf"), std::string::npos)
      << postinst.out;
}

}  // namespace
