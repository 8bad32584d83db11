#pragma once

#include <nlohmann/json.hpp>

#include "cellbench/iso9283/corner_characteristics.hpp"
#include "cellbench/iso9283/path_characteristics.hpp"
#include "cellbench/iso9283/pose_characteristics.hpp"
#include "cellbench/iso9283/weaving_characteristics.hpp"

namespace cellbench::daemon {

/// JSON forms of the ISO 9283 results, shared by `cellbench iso9283 pose|path --json` and the
/// run orchestrator's "characteristics" result (docs/api.md). Field names are stable.

/// KUKA A,B,C convention string printed in every result.
inline constexpr const char* kIsoAbcConvention = "KUKA A,B,C in deg: R = Rz(A) Ry(B) Rx(C)";

/// One pose's AP/RP: {"pose","n","command","barycentre","AP_p","AP_x","AP_y","AP_z","RP_l",
/// "l_mean","S_l"[, "direction"][, "AP_a".."RP_c"]}.
[[nodiscard]] nlohmann::json iso_pose_json(const iso9283::PoseStatistics& s);

/// The conventions block of a pose report.
[[nodiscard]] nlohmann::json iso_pose_conventions_json(const iso9283::PoseOptions& options,
                                                       bool has_orientation);

/// {"poses":[..],"vAP":[..],"distance":[..],"drift":[..],"conventions":{..}}.
[[nodiscard]] nlohmann::json iso_pose_report_json(const iso9283::PoseReport& report,
                                                  const iso9283::PoseOptions& options,
                                                  bool has_orientation);

/// {"AT_p","RT_p"[,"AT_a".."RT_c"][,"v_mean_mm_s","AV_pct","RV_pct","FV_mm_s","velocity_planes"],
///  "planes_used","excluded_planes","planes":[..],"cycles":[..]}.
[[nodiscard]] nlohmann::json iso_path_report_json(const iso9283::PathReport& report);

/// Adds {"CR_mm","CO_mm","corners":[..]} to `j`.
void add_iso_corner_report_json(nlohmann::json& j, const iso9283::CornerReport& report);

/// {"S_c_mm","F_c_hz","S_mean_mm","F_mean_hz","WS_pct","WF_pct","cycles":[..]}.
[[nodiscard]] nlohmann::json iso_weaving_report_json(const iso9283::WeavingReport& report);

/// The conventions block of a path report.
[[nodiscard]] nlohmann::json iso_path_conventions_json(const iso9283::PathOptions& path,
                                                       const iso9283::CornerOptions& corner,
                                                       const iso9283::WeavingOptions& weaving);

}  // namespace cellbench::daemon
