// Runs the real cellbench binary for `calib tool`, `calib joint` and `calib base --robust` on
// seeded synthetic cells written to CSV, as an engineer would run them on exported data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

using cellbench::test::run_process;

struct Cell {
  Eigen::Isometry3d T_tracker_robot = Eigen::Isometry3d::Identity();
  Eigen::Vector3d t_flange_tool{10.0, -20.0, 150.0};
  Eigen::Matrix3d R_flange_tool = cellbench::calib::rotation_from_kuka_abc_deg(30, -10, 5);
};

// CSV of n flange poses (KUKA x,y,z,a,b,c) with tracker points of sigma = noise_mm per axis;
// with `six_dof` also the exact target quaternion. rotation_spread_deg = 0 gives pure translations.
std::string pose_csv(const Cell& c, int n, double noise_mm, bool six_dof, std::uint64_t seed,
                     double rotation_spread_deg = 40.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise_mm);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::ostringstream s;
  s.precision(17);
  s << "# synthetic cell, seed " << seed << "\n";
  s << "x,y,z,a,b,c,tracker_x,tracker_y,tracker_z";
  if (six_dof) s << ",tracker_qw,tracker_qx,tracker_qy,tracker_qz";
  s << "\n";
  for (int i = 0; i < n; ++i) {
    const double sp = rotation_spread_deg;
    const Eigen::Vector3d p(1000 + 300 * uni(rng), 300 * uni(rng), 1000 + 300 * uni(rng));
    const Eigen::Vector3d abc(sp * uni(rng), sp * uni(rng), 180 + sp * uni(rng));
    const Eigen::Isometry3d F =
        cellbench::calib::pose_from_kuka_xyzabc(p.x(), p.y(), p.z(), abc.x(), abc.y(), abc.z());
    const Eigen::Vector3d y =
        c.T_tracker_robot * (F * c.t_flange_tool) + Eigen::Vector3d(g(rng), g(rng), g(rng));
    s << p.x() << "," << p.y() << "," << p.z() << "," << abc.x() << "," << abc.y() << "," << abc.z()
      << "," << y.x() << "," << y.y() << "," << y.z();
    if (six_dof) {
      const Eigen::Quaterniond q(c.T_tracker_robot.linear() * F.linear() * c.R_flange_tool);
      s << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z();
    }
    s << "\n";
  }
  return s.str();
}

std::string base_json(const Eigen::Isometry3d& T) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) R.push_back({T.linear()(r, 0), T.linear()(r, 1), T.linear()(r, 2)});
  const Eigen::Vector3d t = T.translation();
  return nlohmann::json{{"R", R}, {"t", {t.x(), t.y(), t.z()}}}.dump();
}

class CalibToolJointCli : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_.T_tracker_robot.linear() =
        Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized().toRotationMatrix();
    cell_.T_tracker_robot.translation() = Eigen::Vector3d(1200, -400, 2000);
  }
  std::string write(const std::string& name, const std::string& text) {
    return tmp_.write(name, text);
  }

  cellbench::test::TempDir tmp_{"cli_tj"};
  Cell cell_;
};

TEST_F(CalibToolJointCli, ToolWithKnownBase) {
  // sigma 0.05 mm, 40 poses: tool std 0.05 / sqrt(40) = 8 um per axis; bound 5 sigma = 0.04 mm.
  const auto poses = write("poses.csv", pose_csv(cell_, 40, 0.05, false, 1));
  const auto base = write("base.json", base_json(cell_.T_tracker_robot));
  const auto r =
      run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", base, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(j.at("t_flange_tool")[k].get<double>(), cell_.t_flange_tool(k), 0.04);
  }
  EXPECT_TRUE(j.at("R_flange_tool").is_null());
  EXPECT_EQ(j.at("residuals_mm").size(), 40U);
  EXPECT_NEAR(j.at("rms_mm").get<double>(), 0.05 * std::sqrt(3.0), 0.03);

  const auto text = run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", base});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("t_flange_tool (mm): 10.0"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("pose  40 (line 42)"), std::string::npos) << text.out;
}

TEST_F(CalibToolJointCli, ToolRotationFromASixDofTarget) {
  const auto poses = write("poses6.csv", pose_csv(cell_, 20, 0.02, true, 2));
  const auto base = write("base.json", base_json(cell_.T_tracker_robot));
  const auto r =
      run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", base, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j.at("R_flange_tool").is_null());
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(j.at("R_flange_tool")[a][b].get<double>(), cell_.R_flange_tool(a, b), 1e-9);
    }
  }
  EXPECT_NEAR(j.at("abc_flange_tool_deg")[0].get<double>(), 30.0, 1e-6);
  EXPECT_EQ(j.at("rotation_residuals_deg").size(), 20U);
}

TEST_F(CalibToolJointCli, JointSolveAndItsBaseFeedsTheToolCommand) {
  const auto poses = write("poses.csv", pose_csv(cell_, 50, 0.05, false, 3));
  const auto r = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", poses, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // Bounds from the reported 1-sigma values (5 sigma), which themselves follow from the noise.
  for (int k = 0; k < 3; ++k) {
    const double st = j.at("std").at("t_flange_tool_mm")[k].get<double>();
    const double sb = j.at("std").at("t_mm")[k].get<double>();
    EXPECT_GT(st, 0.0);
    EXPECT_LT(st, 0.03);
    EXPECT_NEAR(j.at("t_flange_tool")[k].get<double>(), cell_.t_flange_tool(k), 5 * st);
    EXPECT_NEAR(j.at("base").at("t")[k].get<double>(), cell_.T_tracker_robot.translation()(k),
                5 * sb);
    EXPECT_GT(j.at("std").at("rotation_deg")[k].get<double>(), 0.0);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(j.at("base").at("R")[k][c].get<double>(), cell_.T_tracker_robot.linear()(k, c),
                  1e-3);
    }
  }
  EXPECT_EQ(j.at("residuals_mm").size(), 50U);
  EXPECT_NEAR(j.at("sigma_mm").get<double>(), 0.05, 0.015);

  // The joint output is accepted as BASE.json; with its own base the tool solve returns its tool.
  const auto base = write("joint.json", r.out);
  const auto t =
      run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", base, "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto jt = nlohmann::json::parse(t.out);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(jt.at("t_flange_tool")[k].get<double>(), j.at("t_flange_tool")[k].get<double>(),
                1e-6);
  }

  const auto text = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", poses});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("T_tracker_robot"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("1 sigma"), std::string::npos) << text.out;
}

TEST_F(CalibToolJointCli, PureTranslationsAreReportedAsUnidentifiable) {
  const auto poses = write("trans.csv", pose_csv(cell_, 20, 0.01, false, 4, 0.0));
  const auto r = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", poses});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("unidentifiable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pure translations"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(CalibToolJointCli, BadInputIsExit65WithTheReason) {
  const auto poses = write("poses.csv", pose_csv(cell_, 10, 0.05, false, 5));
  const auto bad_json = write("bad.json", "{\"R\": [[1,0,0],[0,1,0]], \"t\": [0,0,0]}");
  auto r = run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", bad_json});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("3x3"), std::string::npos) << r.err;
  const auto not_rot = write("scaled.json", "{\"R\": [[2,0,0],[0,1,0],[0,0,1]], \"t\": [0,0,0]}");
  r = run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", not_rot});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("not a rotation"), std::string::npos) << r.err;
  const auto garbage = write("garbage.json", "{R: nope");
  r = run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses, "--base", garbage});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;

  const auto missing =
      write("missing.csv", "x,y,z,a,b,tracker_x,tracker_y,tracker_z\n1,2,3,4,5,6,7,8\n");
  r = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", missing});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("missing column 'c'"), std::string::npos) << r.err;
  const auto partial_q = write("partial.csv",
                               "x,y,z,a,b,c,tracker_x,tracker_y,tracker_z,tracker_qw\n"
                               "1,2,3,4,5,6,7,8,9,1\n");
  r = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", partial_q});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("tracker_qx"), std::string::npos) << r.err;
  const auto bad_row = write("badrow.csv",
                             "x,y,z,a,b,c,tracker_x,tracker_y,tracker_z\n"
                             "1,2,3,4,5,6,7,8,9\n1,2,3,4,five,6,7,8,9\n");
  r = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", bad_row});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("badrow.csv:3: column 'b'"), std::string::npos) << r.err;
  const auto few = write("few.csv", pose_csv(cell_, 3, 0.05, false, 6));
  r = run_process({CELLBENCH_CLI, "calib", "joint", "--poses", few});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("at least 4 poses"), std::string::npos) << r.err;
}

TEST_F(CalibToolJointCli, BadUsageIsExit2) {
  const auto poses = write("poses.csv", pose_csv(cell_, 10, 0.05, false, 7));
  EXPECT_EQ(run_process({CELLBENCH_CLI, "calib", "tool", "--poses", poses}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "calib", "joint"}).exit_code, 2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "calib", "joint", "--poses", "/nonexistent.csv"}).exit_code,
            2);
  const auto help = run_process({CELLBENCH_CLI, "calib", "joint", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--poses"), std::string::npos) << help.out;
}

// Pairs (robot, tracker) with sigma 0.05 mm and gross outliers of 10..40 mm at the given rows.
std::string pair_csv(const Eigen::Isometry3d& T, int n, const std::vector<int>& outlier_rows) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0.0, 0.05);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::ostringstream s;
  s.precision(17);
  s << "robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z\n";
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x(1000 + 400 * uni(rng), 400 * uni(rng), 900 + 400 * uni(rng));
    Eigen::Vector3d y = T * x + Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (std::find(outlier_rows.begin(), outlier_rows.end(), i + 1) != outlier_rows.end()) {
      y += (10.0 + 30.0 * std::abs(uni(rng))) *
           Eigen::Vector3d(uni(rng), uni(rng), uni(rng)).normalized();
    }
    s << x.x() << "," << x.y() << "," << x.z() << "," << y.x() << "," << y.y() << "," << y.z()
      << "\n";
  }
  return s.str();
}

TEST_F(CalibToolJointCli, RobustBaseListsTheRejectedRows) {
  const std::vector<int> bad{4, 17, 18, 29};
  const auto pairs = write("pairs.csv", pair_csv(cell_.T_tracker_robot, 30, bad));
  for (const char* loss : {"tukey", "huber"}) {
    const auto r = run_process(
        {CELLBENCH_CLI, "calib", "base", "--pairs", pairs, "--robust", "--loss", loss, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& rejected = j.at("robust").at("rejected");
    std::vector<int> rows;
    for (const auto& e : rejected) {
      rows.push_back(e.at("row").get<int>());
      EXPECT_EQ(e.at("line").get<int>(), e.at("row").get<int>() + 1);  // header on line 1
      EXPECT_NE(e.at("reason").get<std::string>().find("sigma cut"), std::string::npos);
    }
    // Every planted outlier is listed; at most one noise tail beyond the 4.03 sigma cut joins them
    // (P ~ 0.1 % per inlier).
    for (int b : bad)
      EXPECT_NE(std::find(rows.begin(), rows.end(), b), rows.end()) << loss << " " << b;
    EXPECT_LE(rows.size(), bad.size() + 1) << loss;
    EXPECT_NEAR(j.at("t")[0].get<double>(), cell_.T_tracker_robot.translation().x(), 0.1);
    EXPECT_LT(j.at("rms_mm").get<double>(), 0.15);
  }
  const auto text = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", pairs, "--robust"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("of 30 pairs rejected"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("rejected pair 17 (line 18)"), std::string::npos) << text.out;

  // The plain fit on the same file is visibly worse.
  const auto plain = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", pairs, "--json"});
  ASSERT_EQ(plain.exit_code, 0);
  EXPECT_GT(nlohmann::json::parse(plain.out).at("rms_mm").get<double>(), 1.0);

  EXPECT_EQ(run_process(
                {CELLBENCH_CLI, "calib", "base", "--pairs", pairs, "--robust", "--loss", "cauchy"})
                .exit_code,
            2);
}

TEST_F(CalibToolJointCli, RobustOnSeedTable2RejectsNothing) {
  const std::string table2 = std::string(CELLBENCH_TEST_DATA_DIR) + "/seed_table2_pairs.csv";
  const auto r =
      run_process({CELLBENCH_CLI, "calib", "base", "--pairs", table2, "--robust", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("robust").at("rejected").empty());
  EXPECT_EQ(j.at("n"), 5);
  EXPECT_NEAR(j.at("t")[0].get<double>(), 1000.02, 0.01);
  const auto w = write("w.csv",
                       "robot_x,robot_y,robot_z,tracker_x,tracker_y,tracker_z,weight\n"
                       "0,0,0,0,0,0,1\n1,0,0,1,0,0,1\n0,1,0,0,1,0,1\n");
  const auto rw = run_process({CELLBENCH_CLI, "calib", "base", "--pairs", w, "--robust"});
  EXPECT_EQ(rw.exit_code, 65);
  EXPECT_NE(rw.err.find("remove the weight column"), std::string::npos) << rw.err;
}

}  // namespace
