// Runs the real cellbench binary on CSV files, as an engineer would.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

using cellbench::test::run_process;

class CalibBaseCli : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return tmp_.write(name, text);
  }

  cellbench::test::TempDir tmp_{"cli"};
};

const std::string kTable2 = std::string(CELLBENCH_TEST_DATA_DIR) + "/seed_table2_pairs.csv";

TEST_F(CalibBaseCli, JsonOnTable2) {
  const auto r = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", kTable2, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("n"), 5);
  EXPECT_NEAR(j.at("R")[0][2].get<double>(), -1.0, 1e-3);
  EXPECT_NEAR(j.at("R")[1][0].get<double>(), -0.317, 1e-3);
  EXPECT_NEAR(j.at("t")[0].get<double>(), 1000.02, 0.01);
  EXPECT_NEAR(j.at("t")[1].get<double>(), 821.749, 0.01);
  EXPECT_NEAR(j.at("t")[2].get<double>(), -1823.392, 0.01);
  EXPECT_EQ(j.at("quaternion").size(), 4U);
  EXPECT_EQ(j.at("residuals_mm").size(), 5U);
  EXPECT_LT(j.at("rms_mm").get<double>(), 0.01);
  EXPECT_GE(j.at("max_mm").get<double>(), j.at("rms_mm").get<double>());
}

TEST_F(CalibBaseCli, TextReportForPeople) {
  const auto r = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", kTable2});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("T_tracker_robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1000.02"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pair   5 (line 8)"), std::string::npos) << r.out;
}

TEST_F(CalibBaseCli, ColumnsInAnyOrderWithWeights) {
  const auto path = write("w.csv",
                          "weight,tracker_z,tracker_y,tracker_x,robot_z,robot_y,robot_x\n"
                          "1,-917.408,1232.941,-51.708,1051.71,677.68,728.47\n"
                          "2,-851.120,1229.729,-114.406,1114.41,695.69,792.35\n"
                          "1,-647.228,896.118,-79.601,1079.60,444.13,1091.65\n"
                          "1,-783.898,702.322,-345.479,1345.48,216.96,1023.62\n"
                          "1,-1050.294,481.266,-55.135,1055.14,-77.27,841.23\n");
  const auto r = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", path, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out).at("t")[0].get<double>(), 1000.02, 0.01);
}

TEST_F(CalibBaseCli, BadRowIsReportedWithItsLineNumber) {
  const auto path = write("bad.csv",
                          "robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z\n"
                          "# comment\n"
                          "728.47,677.68,1051.71,-51.708,1232.941,-917.408\n"
                          "792.35,695.69,1114.41,-114.406,12x9.729,-851.120\n"
                          "1091.65,444.13,1079.60,-79.601,896.118,-647.228\n");
  const auto r = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", path});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("bad.csv:4: column 'tracker_y': '12x9.729' is not a finite number"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(CalibBaseCli, DegenerateDataIsExit65) {
  const auto path = write("line.csv",
                          "robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z\n"
                          "0,0,0,1,1,1\n"
                          "1,0,0,2,1,1\n"
                          "2,0,0,3,1,1\n");
  const auto r = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", path});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("collinear"), std::string::npos) << r.err;
  const auto few =
      write("few.csv", "robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z\n0,0,0,1,1,1\n");
  const auto r2 = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", few});
  EXPECT_EQ(r2.exit_code, 65);
  EXPECT_NE(r2.err.find("at least 3 point pairs"), std::string::npos) << r2.err;
  const auto missing = write("missing.csv", "robot_x,robot_y,tracker_x,tracker_y,tracker_z\n");
  const auto r3 = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", missing});
  EXPECT_EQ(r3.exit_code, 65);
  EXPECT_NE(r3.err.find("missing column 'robot_z'"), std::string::npos) << r3.err;
}

TEST_F(CalibBaseCli, BadUsageIsExit2) {
  EXPECT_EQ(run_process({CELLBENCH_CLI, "calib", "base"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "calib", "base", "--pairs", "/nonexistent.csv"}).exit_code,
            2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "frobnicate"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_CLI}).exit_code, 2);
  const auto help = run_process({CELLBENCH_CLI, "calib", "base", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--pairs"), std::string::npos) << help.out;
}

}  // namespace
