// Runs the real cellbench binary on ISO 9283 input files, as an engineer would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cellbench/test/run_process.hpp"
#include "cellbench/test/temp_dir.hpp"

namespace {

using cellbench::test::run_process;
using nlohmann::json;

class Iso9283Cli : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return tmp_.write(name, text);
  }

  cellbench::test::TempDir tmp_{"iso_cli"};
};

TEST_F(Iso9283Cli, CubeJsonHasVerticesPlaneAndCoplanarPoses) {
  const auto r = run_process(
      {CELLBENCH_CLI, "iso9283", "cube", "--center", "1000,0,800", "--side", "500", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("plane"), "C1-C2-C7-C8");
  ASSERT_EQ(j.at("cube").size(), 8U);
  EXPECT_EQ(j.at("cube").at("C1"), json::parse("[750.0,-250.0,550.0]"));
  EXPECT_EQ(j.at("cube").at("C7"), json::parse("[1250.0,250.0,1050.0]"));
  ASSERT_EQ(j.at("poses").size(), 5U);
  EXPECT_EQ(j.at("poses")[0].at("name"), "P1");
  EXPECT_EQ(j.at("poses")[0].at("xyz"), json::parse("[1000.0,0.0,800.0]"));
  // P2 = P1 + 0.8 (C1 - P1) = (800, -200, 600).
  EXPECT_EQ(j.at("poses")[1].at("xyz"), json::parse("[800.0,-200.0,600.0]"));
  EXPECT_DOUBLE_EQ(j.at("conventions").at("fraction").get<double>(), 0.1);
  const auto r3 = run_process({CELLBENCH_CLI, "iso9283", "cube", "--center=-100,0,800", "--side",
                               "500", "--plane", "3", "--fraction", "0.12", "--json"});
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  EXPECT_EQ(json::parse(r3.out).at("plane"), "C3-C4-C5-C6");
}

TEST_F(Iso9283Cli, CubeBadUsageIsExit2) {
  EXPECT_EQ(run_process({CELLBENCH_CLI, "iso9283", "cube", "--side", "500"}).exit_code, 2);
  EXPECT_EQ(
      run_process({CELLBENCH_CLI, "iso9283", "cube", "--center", "1,2", "--side", "500"}).exit_code,
      2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "iso9283", "cube", "--center", "1,2,3", "--side", "-5"})
                .exit_code,
            2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "iso9283", "cube", "--center", "1,2,3", "--side", "5",
                         "--fraction", "0.2"})
                .exit_code,
            2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "iso9283", "cube", "--center", "1,2,3", "--side", "5",
                         "--plane", "5"})
                .exit_code,
            2);
  EXPECT_EQ(run_process({CELLBENCH_CLI, "iso9283"}).exit_code, 2);
}

// Pose data: P1 hand case of the library test (AP_p = sqrt 2, RP_l = 2.7729612), orientation about
// Z (AP_c = 1, RP_c = 4.8989795), and P2/P4 for AD/RD (AD_p = 0.1, RD_p = 0.6). Columns shuffled.
std::string pose_csv() {
  return "# recorded by the daemon\n"
         "cycle,pose,x,y,z,cmd_x,cmd_y,cmd_z,a,b,c,cmd_a,cmd_b,cmd_c\n"
         "1,P1,3,1,0,0,0,0,1,0,0,0,0,0\n"
         "2,P1,0,1,0,0,0,0,-1,0,0,0,0,0\n"
         "3,P1,1,2,0,0,0,0,3,0,0,0,0,0\n"
         "4,P1,0,0,0,0,0,0,1,0,0,0,0,0\n"
         "1,P2,0,0,0,0,0,0,0,0,0,0,0,0\n"
         "2,P2,0,0,0,0,0,0,0,0,0,0,0,0\n"
         "3,P2,0,0,0,0,0,0,0,0,0,0,0,0\n"
         "1,P4,100.1,0,0,100,0,0,0,0,0,0,0,0\n"
         "2,P4,99.9,0,0,100,0,0,0,0,0,0,0,0\n"
         "3,P4,100.3,0,0,100,0,0,0,0,0,0,0,0\n";
}

TEST_F(Iso9283Cli, PoseJsonPerPoseWithConventions) {
  const auto path = write("poses.csv", pose_csv());
  const auto r = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", path, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.at("poses").size(), 3U);
  const json& p1 = j.at("poses")[0];
  EXPECT_EQ(p1.at("pose"), "P1");
  EXPECT_EQ(p1.at("n"), 4);
  EXPECT_NEAR(p1.at("AP_p").get<double>(), std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(p1.at("AP_x").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(p1.at("AP_y").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(p1.at("AP_z").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(p1.at("RP_l").get<double>(), 2.7729612339, 1e-9);
  // KUKA A is a rotation about base Z, i.e. the c component.
  EXPECT_NEAR(p1.at("AP_c").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(p1.at("RP_c").get<double>(), 4.8989794856, 1e-8);
  EXPECT_NEAR(p1.at("AP_a").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(p1.at("RP_b").get<double>(), 0.0, 1e-9);
  ASSERT_EQ(j.at("distance").size(), 1U);
  EXPECT_NEAR(j.at("distance")[0].at("AD_p").get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(j.at("distance")[0].at("RD_p").get<double>(), 0.6, 1e-9);
  const json& c = j.at("conventions");
  EXPECT_EQ(c.at("standard_deviation"), "sample, n-1");
  EXPECT_NE(c.at("orientation_deviation").get<std::string>().find("R_attained*R_command^T"),
            std::string::npos);
  EXPECT_NE(c.at("input_orientation").get<std::string>().find("Rz(A) Ry(B) Rx(C)"),
            std::string::npos);
  EXPECT_EQ(c.at("distance_pair"), "P2-P4");
}

TEST_F(Iso9283Cli, PoseWithoutOrientationAndWithDirections) {
  const auto path = write("vap.csv",
                          "pose,cycle,direction,cmd_x,cmd_y,cmd_z,x,y,z\n"
                          "P1,1,+X,0,0,0,0.1,0,0\n"
                          "P1,2,+X,0,0,0,-0.1,0,0\n"
                          "P1,1,+Y,0,0,0,3.1,4,0\n"
                          "P1,2,+Y,0,0,0,2.9,4,0\n");
  const auto r = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", path, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.at("poses").size(), 2U);
  EXPECT_FALSE(j.at("poses")[0].contains("AP_a"));
  EXPECT_EQ(j.at("poses")[1].at("direction"), "+Y");
  ASSERT_EQ(j.at("vAP").size(), 1U);
  EXPECT_NEAR(j.at("vAP")[0].at("vAP_p").get<double>(), 5.0, 1e-9);
  const auto text = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", path});
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("vAP P1: 5.0000 mm"), std::string::npos) << text.out;
}

TEST_F(Iso9283Cli, MalformedPoseDataIsLineNumberedExit65) {
  const auto bad = write("bad.csv",
                         "pose,cycle,cmd_x,cmd_y,cmd_z,x,y,z\n"
                         "P1,1,0,0,0,0,0,0\n"
                         "P1,2,0,0,0,0,0,zz\n");
  auto r = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", bad});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("bad.csv:3: column 'z': 'zz' is not a finite number"), std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  const auto cyc = write("cyc.csv", "pose,cycle,cmd_x,cmd_y,cmd_z,x,y,z\nP1,1.5,0,0,0,0,0,0\n");
  r = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", cyc});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("cyc.csv:2: column 'cycle'"), std::string::npos) << r.err;
  const auto part =
      write("part.csv", "pose,cycle,cmd_x,cmd_y,cmd_z,x,y,z,a,b,c\nP1,1,0,0,0,0,0,0,0,0,0\n");
  r = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", part});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("missing 'cmd_a'"), std::string::npos) << r.err;
  const auto one = write("one.csv", "pose,cycle,cmd_x,cmd_y,cmd_z,x,y,z\nP1,1,0,0,0,0,0,0\n");
  r = run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", one});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("at least 2 cycles"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(
      run_process({CELLBENCH_CLI, "iso9283", "pose", "--input", "/nonexistent.csv"}).exit_code, 2);
}

// Two cycles along x from 0 to 100 mm at 100 mm/s, y offsets 1 and 3: AT = 2, RT = 1, AV = 0.
std::string linear_samples(double y2_stop = 100.0) {
  std::ostringstream s;
  s << "cycle,t,x,y,z\n";
  for (int c = 1; c <= 2; ++c) {
    for (int k = 0; k <= 1000; ++k) {
      const double x = 0.1 * k;
      if (c == 2 && x > y2_stop + 1e-9) break;
      s << c << "," << x / 100.0 << "," << x << "," << (c == 1 ? 1 : 3) << ",0\n";
    }
  }
  return s.str();
}

TEST_F(Iso9283Cli, PathJsonLinear) {
  const auto cmd =
      write("linear.json",
            R"({"type": "linear", "from": [0, 0, 0], "to": [100, 0, 0], "velocity_mm_s": 100,
                             "analysis": {"planes": 20}})");
  const auto samples = write("samples.csv", linear_samples());
  const auto r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples", samples, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j.at("AT_p").get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(j.at("RT_p").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j.at("AV_pct").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(j.at("RV_pct").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(j.at("FV_mm_s").get<double>(), 0.0, 1e-6);
  EXPECT_EQ(j.at("planes").size(), 20U);
  EXPECT_EQ(j.at("planes_used"), 20);
  EXPECT_EQ(j.at("conventions").at("planes"), 20);
  EXPECT_NE(j.at("conventions").at("association").get<std::string>().find("not nearest point"),
            std::string::npos);
  // --planes overrides the file.
  const auto r2 = run_process({CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples",
                               samples, "--json", "--planes", "7"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(json::parse(r2.out).at("planes").size(), 7U);
}

TEST_F(Iso9283Cli, PathCycleThatStopsShortIsListedAndWarned) {
  const auto cmd =
      write("linear.json",
            R"({"type": "linear", "from": [0, 0, 0], "to": [100, 0, 0], "velocity_mm_s": 100,
                             "analysis": {"planes": 10}})");
  const auto samples = write("short.csv", linear_samples(60.0));
  const auto r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples", samples, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("planes_used"), 6);
  EXPECT_EQ(j.at("excluded_planes"), json::parse("[7,8,9,10]"));
  EXPECT_EQ(j.at("cycles")[1].at("missing"), 4);
  EXPECT_NE(r.err.find("warning: 4 normal planes"), std::string::npos) << r.err;
}

TEST_F(Iso9283Cli, PathRectangleReportsCorners) {
  // Perfect robot on a 100 x 100 rectangle (start at the E4-E1 midpoint): CR = CO = 0, AT = 0.
  const auto cmd =
      write("rect.json",
            R"({"type": "rectangle", "corners": [[0,0,0],[100,0,0],[100,100,0],[0,100,0]],
                             "velocity_mm_s": 50})");
  std::ostringstream s;
  s << "cycle,t,x,y,z\n";
  const double pts[6][2] = {{0, 50}, {0, 0}, {100, 0}, {100, 100}, {0, 100}, {0, 50}};
  for (int c = 1; c <= 3; ++c) {
    double t = 0;
    for (int seg = 0; seg < 5; ++seg) {
      for (int k = 0; k < 200; ++k) {
        const double u = k / 200.0;
        s << c << "," << t << "," << pts[seg][0] + u * (pts[seg + 1][0] - pts[seg][0]) << ","
          << pts[seg][1] + u * (pts[seg + 1][1] - pts[seg][1]) << ",0\n";
        t += 0.01;
      }
    }
    s << c << "," << t << ",0,50,0\n";
  }
  const auto samples = write("rect.csv", s.str());
  const auto r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples", samples, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.at("corners").size(), 4U);
  EXPECT_NEAR(j.at("CR_mm").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j.at("CO_mm").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j.at("AT_p").get<double>(), 0.0, 1e-9);
  const auto text =
      run_process({CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples", samples});
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("corner 4"), std::string::npos) << text.out;
}

TEST_F(Iso9283Cli, MalformedPathInputIsExit65) {
  const auto good_cmd = write(
      "c.json", R"({"type": "linear", "from": [0,0,0], "to": [100,0,0], "velocity_mm_s": 100})");
  const auto good_samples = write("s.csv", linear_samples());
  // Time going backwards within a cycle, with both line numbers.
  const auto back = write("back.csv", "cycle,t,x,y,z\n1,0,0,0,0\n1,0.2,20,0,0\n1,0.1,30,0,0\n");
  auto r =
      run_process({CELLBENCH_CLI, "iso9283", "path", "--command", good_cmd, "--samples", back});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("back.csv:4: column 't'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  const auto badjson = write(
      "bad.json", R"({"type": "linear", "from": [0,0], "to": [100,0,0], "velocity_mm_s": 1})");
  r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", badjson, "--samples", good_samples});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("'from' must be an array of 3 numbers"), std::string::npos) << r.err;
  const auto notjson = write("not.json", "{\"type\": ");
  r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", notjson, "--samples", good_samples});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  const auto novel = write("nov.json", R"({"type": "linear", "from": [0,0,0], "to": [100,0,0]})");
  r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", novel, "--samples", good_samples});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("'velocity_mm_s' is missing"), std::string::npos) << r.err;
  const auto kind = write("kind.json", R"({"type": "spline", "velocity_mm_s": 1})");
  r = run_process({CELLBENCH_CLI, "iso9283", "path", "--command", kind, "--samples", good_samples});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("must be linear, circle, polyline or rectangle"), std::string::npos)
      << r.err;
  const auto one = write("one.csv", "cycle,t,x,y,z\n1,0,0,0,0\n1,1,100,0,0\n");
  r = run_process({CELLBENCH_CLI, "iso9283", "path", "--command", good_cmd, "--samples", one});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("at least 2 cycles"), std::string::npos) << r.err;
  EXPECT_EQ(run_process({CELLBENCH_CLI, "iso9283", "path", "--command", good_cmd}).exit_code, 2);
}

TEST_F(Iso9283Cli, PathWithWeave) {
  // 5.5 mm, 2.2 Hz attained against a commanded 5 mm, 2 Hz weave: WS = WF = 10 %.
  const auto cmd =
      write("weave.json",
            R"({"type": "linear", "from": [0,0,0], "to": [1000,0,0], "velocity_mm_s": 100,
                             "weave": {"amplitude_mm": 5, "frequency_hz": 2, "direction": [0,1,0]}})");
  std::ostringstream s;
  s.precision(10);
  s << "cycle,t,x,y,z\n";
  for (int c = 1; c <= 3; ++c) {
    for (int k = 0; k <= 5000; ++k) {
      const double t = 0.002 * k;
      s << c << "," << t << "," << 100 * t << "," << 5.5 * std::sin(2 * M_PI * 2.2 * t) << ",0\n";
    }
  }
  const auto samples = write("weave.csv", s.str());
  const auto r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples", samples, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j.at("weaving").at("WS_pct").get<double>(), 10.0, 0.1);
  EXPECT_NEAR(j.at("weaving").at("WF_pct").get<double>(), 10.0, 0.1);
}

TEST_F(Iso9283Cli, PathReorientationWithOrientationColumns) {
  // Command A goes from 0 to 90 deg along x = 0..100 (slerp about Z is linear in A). Cycle 1 is
  // 0.1 deg ahead, cycle 2 0.3 deg ahead everywhere: c deviations 0.1, 0.3 -> AT_c = 0.2,
  // RT_c = 3 * SD(0.1, 0.3) = 3 * 0.1414214 = 0.4242641; a and b stay 0.
  const auto cmd =
      write("reorient.json",
            R"({"type": "linear", "from": [0,0,0], "to": [100,0,0], "velocity_mm_s": 100,
                             "orientation_abc_deg": [0,0,0], "orientation_end_abc_deg": [90,0,0]})");
  std::ostringstream s;
  s.precision(12);
  s << "cycle,t,x,y,z,a,b,c\n";
  for (int c = 1; c <= 2; ++c) {
    for (int k = 0; k <= 500; ++k) {
      const double x = 0.2 * k;
      s << c << "," << x / 100 << "," << x << ",0,0," << 0.9 * x + (c == 1 ? 0.1 : 0.3) << ",0,0\n";
    }
  }
  const auto samples = write("reorient.csv", s.str());
  const auto r = run_process(
      {CELLBENCH_CLI, "iso9283", "path", "--command", cmd, "--samples", samples, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j.at("AT_c").get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(j.at("RT_c").get<double>(), 0.4242640687, 1e-6);
  EXPECT_NEAR(j.at("AT_a").get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(j.at("AT_p").get<double>(), 0.0, 1e-9);
}

}  // namespace
