#include "cellbench/report/report_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <string>

#include "cellbench/report/characteristic_table.hpp"

namespace cellbench::report {
namespace {

using nlohmann::json;

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

/// A pose test of 5 poses x 4 cycles with known characteristics (values need not be consistent
/// with the points: the renderer shows what the daemon computed).
ReportData pose_data() {
  ReportData d;
  d.run = {{"id", 12},
           {"kind", "test.pose"},
           {"state", "done"},
           {"note", "operator <script>alert(1)</script> & co"},
           {"params", {{"test", "pose"}, {"cycles", 4}}},
           {"created_at_us", 1796000000000000},
           {"ended_at_us", 1796000060000000},
           {"transitions", json::array({{{"t_us", 1796000000000000},
                                         {"from", ""},
                                         {"to", "created"},
                                         {"event", "create"},
                                         {"note", "<b>x</b>"}}})}};
  json poses = json::array();
  for (int k = 1; k <= 5; ++k) {
    poses.push_back({{"pose", "P" + std::to_string(k)},
                     {"n", 4},
                     {"AP_p", 0.1 * k + 0.0123},
                     {"AP_x", 0.01 * k},
                     {"AP_y", -0.02 * k},
                     {"AP_z", 0.03 * k},
                     {"RP_l", 0.004 * k + 0.001}});
  }
  d.results = {{"characteristics",
                {{"test", "pose"},
                 {"poses", poses},
                 {"program", {{"name", "pose accuracy"}, {"clause", "7.2"}, {"cycles", 4}}},
                 {"conventions", {{"rp_formula", "l + 3 S_l"}}},
                 {"has_orientation", false},
                 {"note", "positions only"}}},
               {"summary", {{"cycles", 4}, {"time_scale", 10.0}}}};
  d.calibration = {
      {"id", 3},
      {"run_id", 2},
      {"kind", "joint"},
      {"created_at_us", 1795999990000000},
      {"result",
       {{"rms_mm", 0.02},
        {"tre_mm", 0.03},
        {"residuals",
         json::array({{{"label", "c1"}, {"residual_mm", 0.01}},
                      {{"label", "c2"}, {"residual_mm", 0.03}},
                      {{"label", "c3 <bad>"}, {"residual_mm", 0.2}, {"rejected", true}}})}}}};
  d.config = {
      {"cube", {{"centre_robot_mm", {1200, 0, 1000}}, {"side_mm", 500}, {"plane", "C1-C2-C7-C8"}}},
      {"tracker", {{"protocol", "ndi"}, {"link", "tcp"}, {"frame_rate_hz", 60}}}};
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.002);
  for (int k = 1; k <= 5; ++k) {
    for (int c = 1; c <= 4; ++c) {
      AttainedPose a;
      a.pose = "P" + std::to_string(k);
      a.cycle = c;
      a.cmd_mm = {1000.0 + k, 0.0, 1000.0};
      a.attained_mm = {1000.0 + k + n(rng), n(rng), 1000.0 + n(rng)};
      d.attained.push_back(a);
    }
  }
  d.uncertainty.frame_noise_mm = 0.01;
  d.uncertainty.frames_per_pose = 16.0;
  d.uncertainty.registration_tre_mm = 0.03;
  d.uncertainty.instrument_mpe_mm = 0.0;
  d.uncertainty.frame_period_s = 1.0 / 60.0;
  d.generated_utc = "2026-12-17 03:00:00 UTC";
  d.generator = "test";
  d.notes = {"a note with <tags> & \"quotes\""};
  d.data_files = {{"data/attained_poses.csv", 20}};
  return d;
}

TEST(ReportRenderer, CharacteristicsAppearWithTheirValuesAndUncertainty) {
  const ReportData d = pose_data();
  const ReportRenderer r(d);
  const std::string html = r.html();
  for (int k = 1; k <= 5; ++k) {
    const std::string p = "P" + std::to_string(k);
    // AP_p of P3 is 0.3123 -> "0.3123" in the table row of P3.
    const std::regex row("<tr(?: class=\"warn\")? data-name=\"AP_p\" data-group=\"" + p +
                         "\"><td>[^<]*</td><td>AP_p</td><td class=\"num\">([0-9.]+)</td>");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(html, m, row)) << p;
    EXPECT_NEAR(std::stod(m[1]), 0.1 * k + 0.0123, 1e-4) << p;
  }
  // U(AP_p) = 2 sqrt((0.03/sqrt3)^2 + (0.01/4)^2 / 4) and U(RP_l) = 2 * 3.6159 * 0.01 / 4.
  const double u_ap = 2.0 * std::sqrt(0.03 * 0.03 / 3.0 + 0.0025 * 0.0025 / 4.0);
  const double u_rp = 2.0 * 3.6159 * 0.0025;
  std::map<std::string, double> u;
  for (const auto& row : r.rows()) u[row.group + "/" + row.name] = row.uncertainty;
  EXPECT_NEAR(u["P1/AP_p"], u_ap, 1e-9);
  EXPECT_NEAR(u["P5/RP_l"], u_rp, 1e-9);
  EXPECT_EQ(r.rows().size(), 25U) << "AP_p, AP_x, AP_y, AP_z, RP_l for 5 poses";

  const std::string csv = r.characteristics_csv();
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "group,name,value,unit,U_k2,clause,n,within_25pct");
  EXPECT_NE(csv.find("\nP3,AP_p,0.3123,mm,"), std::string::npos) << csv;
  EXPECT_EQ(count(csv, "\n"), 26);

  const json j = r.results_json();
  EXPECT_EQ(j["characteristics"].size(), 25U);
  EXPECT_EQ(j["run"]["id"], 12);
  EXPECT_DOUBLE_EQ(j["uncertainty"]["u_pose_point_mm"].get<double>(), 0.0025);
}

TEST(ReportRenderer, OneRpCircleOfTheRightRadiusPerPoseAndView) {
  const ReportData d = pose_data();
  const std::string html = ReportRenderer(d).html();
  const std::regex circle(
      "<circle class=\"rp-sphere\" data-r=\"([0-9.e+-]+)\"[^>]* r=\"([0-9.]+)\"");
  std::map<double, int> radii;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), circle);
       it != std::sregex_iterator(); ++it) {
    ++radii[std::stod((*it)[1])];
    EXPECT_GT(std::stod((*it)[2]), 1.0) << "visible on the page";
  }
  ASSERT_EQ(radii.size(), 5U);
  int k = 1;
  for (const auto& [r_um, n] : radii) {
    EXPECT_NEAR(r_um, (0.004 * k + 0.001) * 1000.0, 1e-6) << "RP_l of P" << k << " in um";
    EXPECT_EQ(n, 2) << "XY and XZ";
    ++k;
  }
  EXPECT_EQ(count(html, "<circle class=\"pt\""), 5 * 4 * 2);
  // The calibration residuals: one bar per calibration pose, the rejected one flagged.
  EXPECT_EQ(count(html, "<rect class=\"bar\""), 2);
  EXPECT_EQ(count(html, "<rect class=\"bar flagged\""), 1);
}

TEST(ReportRenderer, EscapesTextAndReferencesNothingOutside) {
  const std::string html = ReportRenderer(pose_data()).html();
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt; &amp; co"), std::string::npos);
  EXPECT_NE(html.find("a note with &lt;tags&gt; &amp; &quot;quotes&quot;"), std::string::npos);
  EXPECT_NE(html.find("c3 &lt;bad&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<b>x</b>"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  // url() only to clip paths inside the page.
  for (auto p = html.find("url("); p != std::string::npos; p = html.find("url(", p + 1)) {
    EXPECT_EQ(html[p + 4], '#') << html.substr(p, 40);
  }
  for (const char* id : {"summary", "robot", "cell", "instrument", "calibration", "conditions",
                         "conventions", "characteristics", "uncertainty", "plots", "pose-clusters",
                         "calibration-residuals", "history", "files"}) {
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
}

TEST(ReportRenderer, PathTestShowsDeviationAndVelocityPlots) {
  ReportData d = pose_data();
  d.attained.clear();
  d.results["characteristics"] = {
      {"test", "path"},
      {"AT_p", 0.25},
      {"RT_p", 0.05},
      {"AV_pct", -1.5},
      {"RV_pct", 2.0},
      {"FV_mm_s", 3.0},
      {"v_mean_mm_s", 246.0},
      {"velocity_planes", 60},
      {"command",
       {{"type", "line"}, {"cycles", 2}, {"velocity_mm_s", 250.0}, {"length_mm", 692.8}}}};
  for (int c = 1; c <= 2; ++c) {
    PathPass p;
    p.cycle = c;
    p.s_mm = {10, 20, 30};
    p.deviation_mm = {0.1 * c, 0.2 * c, 0.15 * c};
    p.speed_mm_s = {249, 250, 251};
    p.max_deviation_mm = 0.2 * c;
    d.path_passes.push_back(p);
    d.velocity.push_back({c, {0.0, 0.1, 0.2}, {0.0, 250.0, 250.0}});
  }
  d.command_velocity_mm_s = 250.0;
  d.velocity_source = "robot";
  const ReportRenderer r(d);
  const std::string html = r.html();
  EXPECT_NE(html.find("id=\"path-deviation\""), std::string::npos);
  EXPECT_NE(html.find("id=\"velocity-profile\""), std::string::npos);
  EXPECT_EQ(count(html, "id=\"path-deviation-plot\""), 1);
  EXPECT_GE(count(html, "<polyline class=\"ln\""), 6);
  EXPECT_EQ(html.find("rp-sphere"), std::string::npos);
  std::map<std::string, double> v;
  for (const auto& row : r.rows()) v[row.name] = row.value;
  EXPECT_DOUBLE_EQ(v["AT_p"], 0.25);
  EXPECT_DOUBLE_EQ(v["AV"], -1.5);
  EXPECT_DOUBLE_EQ(v["FV"], 3.0);
  EXPECT_EQ(r.results_json()["path_deviation"].size(), 2U);
}

TEST(MeasurementUncertainty, CombinesComponentsAsDocumented) {
  UncertaintyInputs in;
  in.frame_noise_mm = 0.02;
  in.frames_per_pose = 4.0;
  in.registration_tre_mm = std::sqrt(3.0) * 0.05;
  in.instrument_mpe_mm = std::sqrt(3.0) * 0.01;
  in.frame_period_s = 0.01;
  const MeasurementUncertainty u(in);
  EXPECT_DOUBLE_EQ(u.pose_point_mm(), 0.01);
  EXPECT_DOUBLE_EQ(u.path_point_mm(), 0.02);
  EXPECT_NEAR(u.registration_mm(), 0.05, 1e-12);
  EXPECT_NEAR(u.instrument_mm(), 0.01, 1e-12);
  EXPECT_NEAR(u.absolute_mm(0.01, 4), std::sqrt(0.0025 + 0.0001 + 0.000025), 1e-12);
  EXPECT_NEAR(u.distance_mm(0.01, 4), std::sqrt(2 * 0.0001 + 2 * 0.000025), 1e-12);
  EXPECT_NEAR(u.speed_mm_s(), std::sqrt(2.0) * 2.0, 1e-12);
  // Without a TRE (a loaded calibration) the registration is taken as 0, not NaN.
  in.registration_tre_mm = UncertaintyInputs::kUnknown;
  EXPECT_DOUBLE_EQ(MeasurementUncertainty(in).registration_mm(), 0.0);
}

}  // namespace
}  // namespace cellbench::report
