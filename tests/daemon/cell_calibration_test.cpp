#include "cellbench/daemon/cell_calibration.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "synthetic_measurements.hpp"

namespace cellbench::daemon {
namespace {

using test::a3;
using test::v3;

TEST(CellCalibration, TransformsAreInverseAndMatchTheMarkerModel) {
  const CellCalibration c = test::truth();
  const std::array<double, 3> p{1234.5, -67.8, 910.1};
  const auto t = c.p_tracker_from_robot(p);
  const auto back = c.p_robot_from_tracker(t);
  EXPECT_LT((v3(back) - v3(p)).norm(), 1e-9);
  EXPECT_LT((v3(t) - test::iso(c) * v3(p)).norm(), 1e-9);
  // Flange pointing straight down at (1000, 0, 1200): the marker 152 mm below, offset in x/y.
  const auto m = c.p_robot_marker({1000.0, 0.0, 1200.0, 0.0, 0.0, 180.0});
  EXPECT_NEAR(m[0], 1003.0, 1e-9);
  EXPECT_NEAR(m[1], 2.0, 1e-9);  // Rx(180) flips y
  EXPECT_NEAR(m[2], 1200.0 - 152.0, 1e-9);
}

TEST(CellCalibration, JsonRoundTrip) {
  CellCalibration c = test::truth();
  c.id = 42;
  c.std_rotation_rad = {1e-5, 2e-5, 3e-5};
  c.std_translation_mm = {0.01, 0.02, 0.03};
  c.std_p_flange_tool_mm = {0.004, 0.005, 0.006};
  c.rms_mm = 0.021;
  c.tre_mm = 0.009;
  const nlohmann::json j = c.to_json();
  for (const char* key :
       {"q_tracker_robot", "t_tracker_robot_mm", "p_flange_tool_mm", "std_rotation_rad",
        "std_translation_mm", "std_p_flange_tool_mm", "rms_mm", "tre_mm"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  nlohmann::json extra = j;
  extra["residuals"] = nlohmann::json::array({1, 2, 3});  // ignored
  const CellCalibration r = CellCalibration::from_json(extra);
  EXPECT_EQ(r.id, std::optional<std::int64_t>(42));
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(r.q_tracker_robot[i], c.q_tracker_robot[i], 1e-15);
  EXPECT_EQ(r.t_tracker_robot_mm, c.t_tracker_robot_mm);
  EXPECT_EQ(r.p_flange_tool_mm, c.p_flange_tool_mm);
  EXPECT_EQ(r.std_rotation_rad, c.std_rotation_rad);
  EXPECT_EQ(r.std_translation_mm, c.std_translation_mm);
  EXPECT_EQ(r.std_p_flange_tool_mm, c.std_p_flange_tool_mm);
  EXPECT_EQ(r.rms_mm, c.rms_mm);
  EXPECT_EQ(r.tre_mm, c.tre_mm);
}

TEST(CellCalibration, FromJsonNormalisesTheQuaternionSign) {
  nlohmann::json j = {{"q_tracker_robot", {-1.0, 0.0, 0.0, 0.0}},
                      {"t_tracker_robot_mm", {1, 2, 3}},
                      {"p_flange_tool_mm", {0, 0, 150}}};
  const CellCalibration c = CellCalibration::from_json(j);
  EXPECT_EQ(c.q_tracker_robot[0], 1.0);
  EXPECT_FALSE(c.id.has_value());
  EXPECT_EQ(c.rms_mm, 0.0);
}

TEST(CellCalibration, FromJsonNamesTheBadKey) {
  const nlohmann::json good = test::truth().to_json();
  const auto message = [](const nlohmann::json& j) {
    try {
      (void)CellCalibration::from_json(j);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  nlohmann::json j = good;
  j.erase("t_tracker_robot_mm");
  EXPECT_NE(message(j).find("missing key 't_tracker_robot_mm'"), std::string::npos) << message(j);
  j = good;
  j["p_flange_tool_mm"] = {1, 2};
  EXPECT_NE(message(j).find("'p_flange_tool_mm' must be an array of 3"), std::string::npos);
  j = good;
  j["q_tracker_robot"] = {2, 0, 0, 0};
  EXPECT_NE(message(j).find("not a unit quaternion"), std::string::npos) << message(j);
  j = good;
  j["rms_mm"] = "x";
  EXPECT_NE(message(j).find("'rms_mm'"), std::string::npos);
  j = good;
  j["std_translation_mm"] = {1, "a", 3};
  EXPECT_NE(message(j).find("'std_translation_mm'[1]"), std::string::npos) << message(j);
  EXPECT_NE(message(nlohmann::json::array()).find("not a JSON object"), std::string::npos);
}

}  // namespace
}  // namespace cellbench::daemon
