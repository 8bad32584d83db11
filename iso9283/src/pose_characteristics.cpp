#include "cellbench/iso9283/pose_characteristics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <utility>

#include "cellbench/iso9283/iso9283_error.hpp"
#include "stats.hpp"

namespace cellbench::iso9283 {
namespace {

/// "P2" < "P10": names compare by their text before a trailing number, then by the number.
bool natural_less(const std::string& a, const std::string& b) {
  const auto split = [](const std::string& s) {
    std::size_t k = s.size();
    while (k > 0 && std::isdigit(static_cast<unsigned char>(s[k - 1])) != 0) --k;
    const std::string digits = s.substr(k);
    // Leading zeros do not matter; more digits is a larger number.
    const std::size_t nz = std::min(digits.find_first_not_of('0'), digits.size());
    return std::make_tuple(s.substr(0, k), digits.size() - nz, digits.substr(nz));
  };
  return split(a) < split(b);
}

using detail::mean;
using detail::sample_sd;

std::string label(const PoseMeasurement& m) {
  return m.direction.empty() ? "pose " + m.pose : "pose " + m.pose + " direction " + m.direction;
}

void check_finite(const PoseMeasurement& m) {
  if (!m.p_mm.allFinite() || !m.p_cmd_mm.allFinite() ||
      (m.has_orientation && (!m.R.allFinite() || !m.R_cmd.allFinite()))) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       label(m) + " cycle " + std::to_string(m.cycle) + ": non-finite value");
  }
}

double rotation_angle_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(A * B.transpose())).angle() * 180.0 / M_PI;
}

// Mean and sample SD of the per-axis components of a list of 3-vectors.
void axis_stats(const std::vector<Eigen::Vector3d>& v, Eigen::Vector3d& m, Eigen::Vector3d& sd) {
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c;
    c.reserve(v.size());
    for (const auto& x : v) c.push_back(x(k));
    m(k) = mean(c);
    sd(k) = sample_sd(c);
  }
}

}  // namespace

PoseStatistics pose_statistics(const std::vector<PoseMeasurement>& ms, const PoseOptions& opt) {
  if (ms.size() < 2) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       (ms.empty() ? std::string("no measurements") : label(ms.front())) +
                           ": AP/RP need at least 2 cycles, got " + std::to_string(ms.size()));
  }
  const PoseMeasurement& first = ms.front();
  PoseStatistics st;
  st.pose = first.pose;
  st.direction = first.direction;
  st.n = ms.size();
  st.p_cmd_mm = first.p_cmd_mm;
  st.has_orientation = first.has_orientation;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& m : ms) {
    check_finite(m);
    if (m.pose != first.pose || m.direction != first.direction) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         "pose_statistics: mixed poses " + label(first) + " and " + label(m));
    }
    if ((m.p_cmd_mm - first.p_cmd_mm).norm() > opt.command_tolerance_mm) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         label(m) + " cycle " + std::to_string(m.cycle) +
                             ": command position differs from cycle " +
                             std::to_string(first.cycle) +
                             " (ISO 9283 needs one command per pose)");
    }
    if (m.has_orientation != first.has_orientation) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         label(m) + ": orientation given for some cycles only");
    }
    if (m.has_orientation && rotation_angle_deg(m.R_cmd, first.R_cmd) > opt.command_tolerance_deg) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         label(m) + " cycle " + std::to_string(m.cycle) +
                             ": command orientation differs from cycle " +
                             std::to_string(first.cycle));
    }
    sum += m.p_mm;
  }
  const double n = static_cast<double>(ms.size());
  st.barycentre_mm = sum / n;
  st.AP_xyz = st.barycentre_mm - st.p_cmd_mm;
  st.AP_p = st.AP_xyz.norm();
  std::vector<double> l;
  l.reserve(ms.size());
  for (const auto& m : ms) l.push_back((m.p_mm - st.barycentre_mm).norm());
  st.l_mean_mm = mean(l);
  st.S_l_mm = sample_sd(l);
  st.RP_l = st.l_mean_mm + 3.0 * st.S_l_mm;
  if (st.has_orientation) {
    std::vector<Eigen::Vector3d> dev;
    dev.reserve(ms.size());
    for (const auto& m : ms) dev.push_back(orientation_deviation_deg(m.R, m.R_cmd, opt.frame));
    Eigen::Vector3d sd;
    axis_stats(dev, st.AP_abc_deg, sd);
    st.RP_abc_deg = 3.0 * sd;
  }
  return st;
}

MultiDirectionalVariation multi_directional_variation(const std::vector<PoseStatistics>& dirs) {
  if (dirs.size() < 2) {
    throw Iso9283Error(
        Iso9283ErrorKind::kInsufficientData,
        "vAP needs at least 2 approach directions, got " + std::to_string(dirs.size()));
  }
  MultiDirectionalVariation v;
  v.pose = dirs.front().pose;
  v.has_orientation = dirs.front().has_orientation;
  for (const auto& d : dirs) {
    v.directions.push_back(d.direction);
    v.has_orientation = v.has_orientation && d.has_orientation;
  }
  for (std::size_t h = 0; h < dirs.size(); ++h) {
    for (std::size_t k = h + 1; k < dirs.size(); ++k) {
      v.vAP_p = std::max(v.vAP_p, (dirs[h].barycentre_mm - dirs[k].barycentre_mm).norm());
      if (v.has_orientation) {
        v.vAP_abc_deg =
            v.vAP_abc_deg.cwiseMax((dirs[h].AP_abc_deg - dirs[k].AP_abc_deg).cwiseAbs());
      }
    }
  }
  return v;
}

DistanceStatistics distance_statistics(const std::vector<PoseMeasurement>& from,
                                       const std::vector<PoseMeasurement>& to,
                                       const PoseOptions& opt) {
  DistanceStatistics d;
  if (from.empty() || to.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       "AD/RD need measurements of both poses");
  }
  d.from = from.front().pose;
  d.to = to.front().pose;
  std::map<std::pair<std::string, int>, const PoseMeasurement*> by_cycle;
  for (const auto& m : to) by_cycle[{m.direction, m.cycle}] = &m;
  std::vector<double> D;
  std::vector<Eigen::Vector3d> Dxyz;
  std::vector<Eigen::Vector3d> Dabc;
  const PoseMeasurement* c1 = &from.front();
  const PoseMeasurement* c2 = nullptr;
  d.has_orientation = true;
  for (const auto& a : from) {
    const auto it = by_cycle.find({a.direction, a.cycle});
    if (it == by_cycle.end()) continue;
    const PoseMeasurement& b = *it->second;
    check_finite(a);
    check_finite(b);
    if (!c2) c2 = &b;
    D.push_back((a.p_mm - b.p_mm).norm());
    Dxyz.push_back((a.p_mm - b.p_mm).cwiseAbs());
    d.has_orientation = d.has_orientation && a.has_orientation && b.has_orientation;
    if (d.has_orientation) {
      Dabc.push_back(orientation_deviation_deg(b.R, a.R, opt.frame).cwiseAbs());
    }
  }
  if (D.size() < 2) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       "AD/RD " + d.from + "-" + d.to + " need at least 2 paired cycles, got " +
                           std::to_string(D.size()));
  }
  d.n = D.size();
  d.D_c_mm = (c1->p_cmd_mm - c2->p_cmd_mm).norm();
  d.D_mean_mm = mean(D);
  d.AD_p = d.D_mean_mm - d.D_c_mm;
  d.RD_p = 3.0 * sample_sd(D);
  Eigen::Vector3d m;
  Eigen::Vector3d sd;
  axis_stats(Dxyz, m, sd);
  d.AD_xyz = m - (c1->p_cmd_mm - c2->p_cmd_mm).cwiseAbs();
  d.RD_xyz = 3.0 * sd;
  if (d.has_orientation) {
    axis_stats(Dabc, m, sd);
    d.AD_abc_deg = m - orientation_deviation_deg(c2->R_cmd, c1->R_cmd, opt.frame).cwiseAbs();
    d.RD_abc_deg = 3.0 * sd;
  }
  return d;
}

DriftStatistics drift_statistics(const PoseStatistics& first, const PoseStatistics& last) {
  DriftStatistics d;
  d.pose = first.pose;
  d.dAP_p = std::abs(first.AP_p - last.AP_p);
  d.dRP_l = std::abs(first.RP_l - last.RP_l);
  d.has_orientation = first.has_orientation && last.has_orientation;
  if (d.has_orientation) {
    d.dAP_abc_deg = (first.AP_abc_deg - last.AP_abc_deg).cwiseAbs();
    d.dRP_abc_deg = (first.RP_abc_deg - last.RP_abc_deg).cwiseAbs();
  }
  return d;
}

Exchangeability exchangeability(const std::vector<PoseStatistics>& robots) {
  if (robots.size() < 2) {
    throw Iso9283Error(
        Iso9283ErrorKind::kInsufficientData,
        "exchangeability needs at least 2 robots, got " + std::to_string(robots.size()));
  }
  Exchangeability e;
  e.pose = robots.front().pose;
  e.robots = robots.size();
  e.has_orientation = true;
  for (const auto& r : robots) e.has_orientation = e.has_orientation && r.has_orientation;
  for (std::size_t h = 0; h < robots.size(); ++h) {
    for (std::size_t k = h + 1; k < robots.size(); ++k) {
      e.E_p = std::max(e.E_p, (robots[h].barycentre_mm - robots[k].barycentre_mm).norm());
      if (e.has_orientation) {
        e.E_abc_deg =
            e.E_abc_deg.cwiseMax((robots[h].AP_abc_deg - robots[k].AP_abc_deg).cwiseAbs());
      }
    }
  }
  return e;
}

PoseReport analyze_poses(const std::vector<PoseMeasurement>& ms, const PoseOptions& opt) {
  // Group by pose, then by direction (directions in the order of first appearance).
  std::vector<std::string> pose_order;
  std::map<std::string, std::vector<std::string>> dir_order;
  std::map<std::pair<std::string, std::string>, std::vector<PoseMeasurement>> groups;
  std::map<std::string, std::vector<PoseMeasurement>> by_pose;
  for (const auto& m : ms) {
    if (!by_pose.count(m.pose)) pose_order.push_back(m.pose);
    by_pose[m.pose].push_back(m);
    auto& dirs = dir_order[m.pose];
    if (std::find(dirs.begin(), dirs.end(), m.direction) == dirs.end()) dirs.push_back(m.direction);
    groups[{m.pose, m.direction}].push_back(m);
  }
  if (pose_order.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData, "no pose measurements");
  }
  // Report the poses in name order (P1, P2, ..., P10: a trailing number compares as a number),
  // not in the order the program visits them (P1, P5, P4, P3, P2 in the standard pose test).
  std::stable_sort(pose_order.begin(), pose_order.end(), natural_less);
  PoseReport report;
  for (const auto& pose : pose_order) {
    std::vector<PoseStatistics> per_dir;
    for (const auto& dir : dir_order[pose]) {
      auto& g = groups[{pose, dir}];
      std::map<int, int> seen;
      for (const auto& m : g) {
        if (++seen[m.cycle] > 1) {
          throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                             label(m) + ": cycle " + std::to_string(m.cycle) + " appears twice");
        }
      }
      per_dir.push_back(pose_statistics(g, opt));
      report.poses.push_back(per_dir.back());
      if (opt.drift_cycles > 0) {
        std::sort(g.begin(), g.end(),
                  [](const auto& a, const auto& b) { return a.cycle < b.cycle; });
        if (g.size() < 2 * opt.drift_cycles) {
          throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                             label(g.front()) + ": drift needs 2 x " +
                                 std::to_string(opt.drift_cycles) + " cycles, got " +
                                 std::to_string(g.size()));
        }
        const auto k = static_cast<std::ptrdiff_t>(opt.drift_cycles);
        const std::vector<PoseMeasurement> head(g.begin(), g.begin() + k);
        const std::vector<PoseMeasurement> tail(g.end() - k, g.end());
        DriftStatistics d =
            drift_statistics(pose_statistics(head, opt), pose_statistics(tail, opt));
        if (!dir.empty()) d.pose += " direction " + dir;
        report.drift.push_back(d);
      }
    }
    if (per_dir.size() >= 2)
      report.multi_directional.push_back(multi_directional_variation(per_dir));
  }
  if (by_pose.count(opt.distance_from) && by_pose.count(opt.distance_to) &&
      opt.distance_from != opt.distance_to) {
    report.distances.push_back(
        distance_statistics(by_pose[opt.distance_from], by_pose[opt.distance_to], opt));
  }
  return report;
}

}  // namespace cellbench::iso9283
