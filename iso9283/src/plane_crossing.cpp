#include "cellbench/iso9283/plane_crossing.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace cellbench::iso9283 {
namespace {

struct PlaneEq {
  Eigen::Vector3d n;
  double offset;  // n . c
  Eigen::Vector3d c;
};

}  // namespace

std::vector<PlaneCrossing> associate_crossings(const Trajectory& tr,
                                               const std::vector<NormalPlane>& planes,
                                               const AssociationOptions& opt) {
  std::vector<PlaneCrossing> out(planes.size());
  const std::size_t N = tr.size();
  const std::size_t m = planes.size();
  if (N < 2 || m == 0) return out;
  std::vector<PlaneEq> eq(m);
  for (std::size_t i = 0; i < m; ++i) {
    eq[i] = {planes[i].normal, planes[i].normal.dot(planes[i].point_mm), planes[i].point_mm};
  }
  const double cap2 = opt.capture_radius_mm * opt.capture_radius_mm;
  const auto P = [&tr](std::size_t k) { return tr.p_mm.col(static_cast<Eigen::Index>(k)); };
  const auto dist = [&](std::size_t i, std::size_t k) { return eq[i].n.dot(P(k)) - eq[i].offset; };

  // Records the crossing of plane i between samples k and k+1 if it is valid; returns success.
  const auto try_cross = [&](std::size_t i, std::size_t k, double d0, double d1) {
    if (!(d0 <= 0.0 && d1 > 0.0)) return false;
    const double u = d0 / (d0 - d1);
    const Eigen::Vector3d x = P(k) + u * (P(k + 1) - P(k));
    if ((x - eq[i].c).squaredNorm() > cap2) return false;
    PlaneCrossing& c = out[i];
    c.found = true;
    c.sample = k;
    c.p_mm = x;
    c.t_s = tr.t_s[k] + u * (tr.t_s[k + 1] - tr.t_s[k]);
    const std::size_t lo = k >= opt.velocity_half_window ? k - opt.velocity_half_window : 0;
    const std::size_t hi = std::min(N - 1, k + 1 + opt.velocity_half_window);
    c.v_mm_s = (P(hi) - P(lo)).norm() / (tr.t_s[hi] - tr.t_s[lo]);
    if (tr.has_orientation()) {
      const auto qa = tr.q_wxyz.col(static_cast<Eigen::Index>(k));
      const auto qb = tr.q_wxyz.col(static_cast<Eigen::Index>(k + 1));
      const Eigen::Quaterniond a(qa(0), qa(1), qa(2), qa(3));
      const Eigen::Quaterniond b(qb(0), qb(1), qb(2), qb(3));
      const Eigen::Quaterniond q = a.normalized().slerp(u, b.normalized());
      c.q_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    }
    return true;
  };

  // A recording that starts late (first sample already partway along the path) would leave the
  // walk behind planes it can never cross again. Start at the first plane whose command point is
  // within the capture radius of the first sample and not yet passed; if there is none, at plane 0.
  // The lowest index wins, so on a closed path (start near the first and the last plane) the walk
  // starts at the first plane. O(planes), once per cycle.
  std::size_t i = 0;
  for (std::size_t j = 0; j < m; ++j) {
    if ((P(0) - eq[j].c).squaredNorm() <= cap2 && dist(j, 0) <= 0.0) {
      i = j;
      break;
    }
  }
  std::size_t k = 0;
  double d0 = dist(i, 0);
  while (i < m && k + 1 < N) {
    const double d1 = dist(i, k + 1);
    if (try_cross(i, k, d0, d1)) {
      if (++i < m) d0 = dist(i, k);  // the next plane may be crossed in the same sample pair
      continue;
    }
    if (d1 > 0.0) {
      // Past plane i without a valid crossing: see whether a later plane is crossed here.
      bool jumped = false;
      for (std::size_t j = i + 1; j < m && j <= i + opt.lookahead_planes; ++j) {
        if (try_cross(j, k, dist(j, k), dist(j, k + 1))) {
          i = j + 1;  // planes before j stay missing
          if (i < m) d0 = dist(i, k);
          jumped = true;
          break;
        }
      }
      if (jumped) continue;
    }
    ++k;
    d0 = d1;
  }
  return out;
}

}  // namespace cellbench::iso9283
