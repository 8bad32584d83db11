#include "cellbench/daemon/cell_calibration.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "calibration_eigen.hpp"

namespace cellbench::daemon {
namespace {

using detail::arr;
using detail::vec;

template <std::size_t N>
std::array<double, N> read_array(const nlohmann::json& j, const char* key, bool required,
                                 const std::array<double, N>& fallback) {
  if (!j.contains(key)) {
    if (required)
      throw std::invalid_argument(std::string("calibration: missing key '") + key + "'");
    return fallback;
  }
  const nlohmann::json& v = j.at(key);
  if (!v.is_array() || v.size() != N) {
    throw std::invalid_argument(std::string("calibration: '") + key + "' must be an array of " +
                                std::to_string(N) + " numbers");
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      throw std::invalid_argument(std::string("calibration: '") + key + "'[" + std::to_string(i) +
                                  "] is not a finite number");
    }
    out[i] = v[i].get<double>();
  }
  return out;
}

double read_number(const nlohmann::json& j, const char* key, double fallback) {
  if (!j.contains(key)) return fallback;
  const nlohmann::json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw std::invalid_argument(std::string("calibration: '") + key + "' is not a finite number");
  }
  return v.get<double>();
}

}  // namespace

std::array<double, 3> CellCalibration::p_robot_from_tracker(const std::array<double, 3>& p) const {
  return arr(detail::T_tracker_robot(*this).inverse() * vec(p));
}

std::array<double, 3> CellCalibration::p_tracker_from_robot(const std::array<double, 3>& p) const {
  return arr(detail::T_tracker_robot(*this) * vec(p));
}

std::array<double, 3> CellCalibration::p_robot_marker(const std::array<double, 6>& flange) const {
  return arr(detail::flange_pose(flange) * vec(p_flange_tool_mm));
}

nlohmann::json CellCalibration::to_json() const {
  nlohmann::json j = {{"q_tracker_robot", q_tracker_robot},
                      {"t_tracker_robot_mm", t_tracker_robot_mm},
                      {"p_flange_tool_mm", p_flange_tool_mm},
                      {"std_rotation_rad", std_rotation_rad},
                      {"std_translation_mm", std_translation_mm},
                      {"std_p_flange_tool_mm", std_p_flange_tool_mm},
                      {"rms_mm", rms_mm},
                      {"tre_mm", tre_mm}};
  if (id) j["id"] = *id;
  return j;
}

CellCalibration CellCalibration::from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("calibration: not a JSON object");
  CellCalibration c;
  const std::array<double, 4> q = read_array<4>(j, "q_tracker_robot", true, {});
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-3) {
    throw std::invalid_argument("calibration: 'q_tracker_robot' is not a unit quaternion (norm " +
                                std::to_string(norm) + ")");
  }
  c.q_tracker_robot = detail::quat_arr(detail::quat(q));
  c.t_tracker_robot_mm = read_array<3>(j, "t_tracker_robot_mm", true, {});
  c.p_flange_tool_mm = read_array<3>(j, "p_flange_tool_mm", true, {});
  c.std_rotation_rad = read_array<3>(j, "std_rotation_rad", false, {});
  c.std_translation_mm = read_array<3>(j, "std_translation_mm", false, {});
  c.std_p_flange_tool_mm = read_array<3>(j, "std_p_flange_tool_mm", false, {});
  c.rms_mm = read_number(j, "rms_mm", 0.0);
  c.tre_mm = read_number(j, "tre_mm", 0.0);
  if (j.contains("id")) {
    if (!j.at("id").is_number_integer())
      throw std::invalid_argument("calibration: 'id' is not an integer");
    c.id = j.at("id").get<std::int64_t>();
  }
  return c;
}

}  // namespace cellbench::daemon
