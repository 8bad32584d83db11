#include "cellbench/iso9283/path_characteristics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"
#include "stats.hpp"

namespace cellbench::iso9283 {

using detail::mean;
using detail::sample_sd;

PathReport analyze_path(const CommandPath& command, const std::vector<Trajectory>& cycles,
                        const PathOptions& opt) {
  if (cycles.size() < 2) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       "AT/RT need at least 2 cycles, got " + std::to_string(cycles.size()));
  }
  if (!(opt.association.capture_radius_mm > 0.0) ||
      !(opt.velocity_margin_fraction >= 0.0 && opt.velocity_margin_fraction < 0.5)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "capture radius must be positive and the velocity margin in [0, 0.5)");
  }
  for (const auto& c : cycles) validate(c);
  const std::vector<NormalPlane> planes = command.normal_planes(opt.planes, opt.margin_fraction);
  const std::size_t m = planes.size();
  const std::size_t n = cycles.size();
  const std::size_t need =
      opt.min_cycles_per_plane == 0 ? n : std::min(opt.min_cycles_per_plane, n);

  PathReport rep;
  rep.has_orientation = command.has_orientation();
  for (const auto& c : cycles) rep.has_orientation = rep.has_orientation && c.has_orientation();
  rep.v_c_mm_s = command.velocity_mm_s();

  std::vector<std::vector<PlaneCrossing>> cross;
  cross.reserve(n);
  for (const auto& c : cycles) cross.push_back(associate_crossings(c, planes, opt.association));

  rep.planes.resize(m);
  std::vector<Eigen::Matrix3d> R_cmd;
  if (rep.has_orientation) {
    R_cmd.reserve(m);
    for (const auto& p : planes) R_cmd.push_back(command.orientation_at(p.s_mm));
  }
  for (std::size_t i = 0; i < m; ++i) {
    PlaneResult& r = rep.planes[i];
    r.plane = planes[i];
    const double seg0 = command.segment_start_mm(planes[i].segment);
    const double segl = command.segment_length_mm(planes[i].segment);
    const double local = planes[i].s_mm - seg0;
    r.velocity_window = local >= opt.velocity_margin_fraction * segl &&
                        local <= (1.0 - opt.velocity_margin_fraction) * segl;
    std::vector<Eigen::Vector3d> pts;
    std::vector<Eigen::Vector3d> dev;
    std::vector<double> v;
    for (std::size_t j = 0; j < n; ++j) {
      const PlaneCrossing& c = cross[j][i];
      if (!c.found) continue;
      pts.push_back(c.p_mm);
      v.push_back(c.v_mm_s);
      if (rep.has_orientation) {
        const Eigen::Quaterniond q(c.q_wxyz(0), c.q_wxyz(1), c.q_wxyz(2), c.q_wxyz(3));
        dev.push_back(orientation_deviation_deg(q.toRotationMatrix(), R_cmd[i], opt.frame));
      }
    }
    r.n = pts.size();
    if (r.n == 0) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& p : pts) sum += p;
    r.barycentre_mm = sum / static_cast<double>(r.n);
    r.AT_mm = (r.barycentre_mm - planes[i].point_mm).norm();
    std::vector<double> l;
    for (const auto& p : pts) l.push_back((p - r.barycentre_mm).norm());
    r.RT_mm = mean(l) + 3.0 * sample_sd(l);
    r.v_mean_mm_s = mean(v);
    if (rep.has_orientation) {
      for (int a = 0; a < 3; ++a) {
        std::vector<double> comp;
        for (const auto& d : dev) comp.push_back(d(a));
        r.AT_abc_deg(a) = std::abs(mean(comp));
        r.RT_abc_deg(a) = 3.0 * sample_sd(comp);
      }
    }
    r.used = r.n >= need && r.n >= 2;
    if (!r.used) continue;
    ++rep.planes_used;
    rep.AT_p = std::max(rep.AT_p, r.AT_mm);
    rep.RT_p = std::max(rep.RT_p, r.RT_mm);
    rep.AT_abc_deg = rep.AT_abc_deg.cwiseMax(r.AT_abc_deg);
    rep.RT_abc_deg = rep.RT_abc_deg.cwiseMax(r.RT_abc_deg);
  }
  if (rep.planes_used == 0) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       "no normal plane was crossed by " + std::to_string(need) +
                           " cycles (check the command path, the capture radius of " +
                           std::to_string(opt.association.capture_radius_mm) +
                           " mm and the frame)");
  }

  // Path velocity over the constant-velocity window.
  std::vector<double> vbar;
  for (std::size_t j = 0; j < n; ++j) {
    PathCycleSummary s;
    s.cycle = cycles[j].cycle;
    s.samples = cycles[j].size();
    std::vector<double> v;
    for (std::size_t i = 0; i < m; ++i) {
      if (cross[j][i].found) {
        ++s.crossings;
        if (rep.planes[i].velocity_window) v.push_back(cross[j][i].v_mm_s);
      }
    }
    s.missing = m - s.crossings;
    if (!v.empty()) {
      s.v_mean_mm_s = mean(v);
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      s.v_spread_mm_s = *hi - *lo;
      vbar.push_back(s.v_mean_mm_s);
      rep.FV_mm_s = std::max(rep.FV_mm_s, s.v_spread_mm_s);
      rep.velocity_planes = std::max(rep.velocity_planes, v.size());
    }
    rep.cycles.push_back(s);
  }
  if (rep.v_c_mm_s > 0.0 && vbar.size() >= 2) {
    rep.has_velocity = true;
    rep.v_mean_mm_s = mean(vbar);
    rep.AV_pct = (rep.v_mean_mm_s - rep.v_c_mm_s) / rep.v_c_mm_s * 100.0;
    rep.RV_pct = 3.0 * sample_sd(vbar) / rep.v_c_mm_s * 100.0;
  } else {
    rep.FV_mm_s = 0.0;
  }
  return rep;
}

}  // namespace cellbench::iso9283
