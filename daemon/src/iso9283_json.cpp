#include "cellbench/daemon/iso9283_json.hpp"

#include <string>

#include "cellbench/iso9283/orientation.hpp"

namespace cellbench::daemon {
namespace {

using nlohmann::json;
namespace iso = cellbench::iso9283;

json arr(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

const char* combination_name(iso::CycleCombination c) {
  return c == iso::CycleCombination::kMean ? "mean" : "max";
}

}  // namespace

json iso_pose_json(const iso::PoseStatistics& s) {
  json j = {{"pose", s.pose},
            {"n", s.n},
            {"command", arr(s.p_cmd_mm)},
            {"barycentre", arr(s.barycentre_mm)},
            {"AP_p", s.AP_p},
            {"AP_x", s.AP_xyz.x()},
            {"AP_y", s.AP_xyz.y()},
            {"AP_z", s.AP_xyz.z()},
            {"RP_l", s.RP_l},
            {"l_mean", s.l_mean_mm},
            {"S_l", s.S_l_mm}};
  if (!s.direction.empty()) j["direction"] = s.direction;
  if (s.has_orientation) {
    j["AP_a"] = s.AP_abc_deg.x();
    j["AP_b"] = s.AP_abc_deg.y();
    j["AP_c"] = s.AP_abc_deg.z();
    j["RP_a"] = s.RP_abc_deg.x();
    j["RP_b"] = s.RP_abc_deg.y();
    j["RP_c"] = s.RP_abc_deg.z();
  }
  return j;
}

json iso_pose_conventions_json(const iso::PoseOptions& o, bool has_orientation) {
  json c = {{"frame", "robot base (or a frame parallel to it)"},
            {"units", "mm, deg"},
            {"input_orientation", kIsoAbcConvention},
            {"standard_deviation", "sample, n-1"},
            {"AP", "barycentre - command (per pose, per direction)"},
            {"RP_l", "l_mean + 3 S_l (a radius)"},
            {"vAP", "max distance between the barycentres of the approach directions"},
            {"AD_axes", "mean |x1 - x2| - |xc1 - xc2| (absolute per-axis differences)"},
            {"RD", "3 S_D (read as +/-)"},
            {"distance_pair", o.distance_from + "-" + o.distance_to},
            {"drift_cycles", o.drift_cycles},
            {"command_tolerance_mm", o.command_tolerance_mm}};
  if (has_orientation) {
    c["orientation_deviation"] = iso::describe(o.frame);
    c["RP_abc"] = "3 S of the deviations (read as +/-); no combined orientation RP";
  }
  return c;
}

json iso_pose_report_json(const iso::PoseReport& r, const iso::PoseOptions& o,
                          bool has_orientation) {
  json j;
  j["poses"] = json::array();
  for (const auto& p : r.poses) j["poses"].push_back(iso_pose_json(p));
  j["vAP"] = json::array();
  for (const auto& v : r.multi_directional) {
    json e = {{"pose", v.pose}, {"directions", v.directions}, {"vAP_p", v.vAP_p}};
    if (v.has_orientation) {
      e["vAP_a"] = v.vAP_abc_deg.x();
      e["vAP_b"] = v.vAP_abc_deg.y();
      e["vAP_c"] = v.vAP_abc_deg.z();
    }
    j["vAP"].push_back(e);
  }
  j["distance"] = json::array();
  for (const auto& d : r.distances) {
    json e = {{"from", d.from},
              {"to", d.to},
              {"n", d.n},
              {"D_c", d.D_c_mm},
              {"D_mean", d.D_mean_mm},
              {"AD_p", d.AD_p},
              {"AD_x", d.AD_xyz.x()},
              {"AD_y", d.AD_xyz.y()},
              {"AD_z", d.AD_xyz.z()},
              {"RD_p", d.RD_p},
              {"RD_x", d.RD_xyz.x()},
              {"RD_y", d.RD_xyz.y()},
              {"RD_z", d.RD_xyz.z()}};
    if (d.has_orientation) {
      e["AD_a"] = d.AD_abc_deg.x();
      e["AD_b"] = d.AD_abc_deg.y();
      e["AD_c"] = d.AD_abc_deg.z();
      e["RD_a"] = d.RD_abc_deg.x();
      e["RD_b"] = d.RD_abc_deg.y();
      e["RD_c"] = d.RD_abc_deg.z();
    }
    j["distance"].push_back(e);
  }
  j["drift"] = json::array();
  for (const auto& d : r.drift) {
    json e = {{"pose", d.pose}, {"dAP_p", d.dAP_p}, {"dRP_l", d.dRP_l}};
    if (d.has_orientation) {
      e["dAP_abc"] = arr(d.dAP_abc_deg);
      e["dRP_abc"] = arr(d.dRP_abc_deg);
    }
    j["drift"].push_back(e);
  }
  j["conventions"] = iso_pose_conventions_json(o, has_orientation);
  return j;
}

json iso_path_report_json(const iso::PathReport& r) {
  json j;
  j["AT_p"] = r.AT_p;
  j["RT_p"] = r.RT_p;
  if (r.has_orientation) {
    j["AT_a"] = r.AT_abc_deg.x();
    j["AT_b"] = r.AT_abc_deg.y();
    j["AT_c"] = r.AT_abc_deg.z();
    j["RT_a"] = r.RT_abc_deg.x();
    j["RT_b"] = r.RT_abc_deg.y();
    j["RT_c"] = r.RT_abc_deg.z();
  }
  if (r.has_velocity) {
    j["v_mean_mm_s"] = r.v_mean_mm_s;
    j["AV_pct"] = r.AV_pct;
    j["RV_pct"] = r.RV_pct;
    j["FV_mm_s"] = r.FV_mm_s;
    j["velocity_planes"] = r.velocity_planes;
  }
  j["planes_used"] = r.planes_used;
  j["excluded_planes"] = json::array();
  j["planes"] = json::array();
  for (std::size_t i = 0; i < r.planes.size(); ++i) {
    const auto& p = r.planes[i];
    json e = {{"i", i + 1},
              {"s_mm", p.plane.s_mm},
              {"point", arr(p.plane.point_mm)},
              {"n", p.n},
              {"used", p.used},
              {"barycentre", arr(p.barycentre_mm)},
              {"AT_mm", p.AT_mm},
              {"RT_mm", p.RT_mm},
              {"v_mean_mm_s", p.v_mean_mm_s},
              {"velocity_window", p.velocity_window}};
    if (r.has_orientation) {
      e["AT_abc"] = arr(p.AT_abc_deg);
      e["RT_abc"] = arr(p.RT_abc_deg);
    }
    j["planes"].push_back(e);
    if (!p.used) j["excluded_planes"].push_back(i + 1);
  }
  j["cycles"] = json::array();
  for (const auto& c : r.cycles) {
    j["cycles"].push_back({{"cycle", c.cycle},
                           {"samples", c.samples},
                           {"crossings", c.crossings},
                           {"missing", c.missing},
                           {"v_mean_mm_s", c.v_mean_mm_s}});
  }
  return j;
}

void add_iso_corner_report_json(json& j, const iso::CornerReport& cr) {
  j["CR_mm"] = cr.CR_mm;
  j["CO_mm"] = cr.CO_mm;
  j["corners"] = json::array();
  for (const auto& c : cr.corners) {
    j["corners"].push_back({{"corner", c.corner.index + 1},
                            {"point", arr(c.corner.point_mm)},
                            {"CR_mm", c.CR},
                            {"CO_mm", c.CO},
                            {"CR_cycles", c.CR_mm},
                            {"CO_cycles", c.CO_mm},
                            {"cycles", c.cycles},
                            {"missing", c.missing},
                            {"window_mm", c.window_mm}});
  }
}

json iso_weaving_report_json(const iso::WeavingReport& w) {
  json j = {{"S_c_mm", w.S_c_mm},       {"F_c_hz", w.F_c_hz}, {"S_mean_mm", w.S_mean_mm},
            {"F_mean_hz", w.F_mean_hz}, {"WS_pct", w.WS_pct}, {"WF_pct", w.WF_pct}};
  j["cycles"] = json::array();
  for (const auto& c : w.cycles) {
    j["cycles"].push_back({{"cycle", c.cycle},
                           {"half_waves", c.half_waves},
                           {"stroke_mm", c.stroke_mm},
                           {"frequency_hz", c.frequency_hz}});
  }
  return j;
}

json iso_path_conventions_json(const iso::PathOptions& o, const iso::CornerOptions& corner,
                               const iso::WeavingOptions& weaving) {
  return {
      {"frame", "robot base, mm"},
      {"association",
       "normal plane through each command point; first crossing in the direction of travel, "
       "interpolated "
       "linearly between the samples either side (orientation: slerp); not nearest point, not time "
       "alignment"},
      {"planes", o.planes},
      {"margin_fraction", o.margin_fraction},
      {"capture_radius_mm", o.association.capture_radius_mm},
      {"lookahead_planes", o.association.lookahead_planes},
      {"min_cycles_per_plane",
       o.min_cycles_per_plane == 0 ? std::string("all") : std::to_string(o.min_cycles_per_plane)},
      {"standard_deviation", "sample, n-1"},
      {"RT", "max over planes of l_mean + 3 S_l"},
      {"velocity", "chord over samples k-w..k+1+w around the crossing"},
      {"velocity_half_window", o.association.velocity_half_window},
      {"velocity_margin_fraction", o.velocity_margin_fraction},
      {"orientation_deviation", iso::describe(o.frame)},
      {"input_orientation", kIsoAbcConvention},
      {"corner_window_mm", corner.window_mm == 0.0 ? json("half the shorter adjacent segment")
                                                   : json(corner.window_mm)},
      {"corner_combination", combination_name(corner.combination)},
      {"CO",
       "largest distance beyond the outgoing segment's line towards the outside of the corner"},
      {"weave_margin_fraction", weaving.margin_fraction},
      {"weave_hysteresis_fraction", weaving.hysteresis_fraction},
      {"weave_stroke", "amplitude (half the peak-to-peak width)"},
  };
}

}  // namespace cellbench::daemon
