#include "cellbench/iso9283/corner_characteristics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

// First k >= from with a crossing of plane (c, n) from <= 0 to > 0 between samples k and k+1 within
// `cap` of c.
std::optional<std::size_t> find_crossing(const Trajectory& tr, std::size_t from,
                                         const Eigen::Vector3d& c, const Eigen::Vector3d& n,
                                         double cap) {
  for (std::size_t k = from; k + 1 < tr.size(); ++k) {
    const Eigen::Vector3d a = tr.p_mm.col(static_cast<Eigen::Index>(k));
    const Eigen::Vector3d b = tr.p_mm.col(static_cast<Eigen::Index>(k + 1));
    const double d0 = n.dot(a - c);
    const double d1 = n.dot(b - c);
    if (d0 <= 0.0 && d1 > 0.0) {
      const Eigen::Vector3d x = a + d0 / (d0 - d1) * (b - a);
      if ((x - c).norm() <= cap) return k;
    }
  }
  return std::nullopt;
}

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

}  // namespace

CornerReport analyze_corners(const CommandPath& command, const std::vector<Trajectory>& cycles,
                             const CornerOptions& opt) {
  const std::vector<PathCorner> corners = command.corners();
  if (corners.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kDegenerate, "the command path has no corners");
  }
  if (cycles.empty()) throw Iso9283Error(Iso9283ErrorKind::kInsufficientData, "no cycles");
  if (!(opt.window_mm >= 0.0) || !(opt.capture_radius_mm >= 0.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "corner window and capture must be >= 0");
  }
  for (const auto& c : cycles) validate(c);
  CornerReport rep;
  for (const auto& corner : corners) {
    CornerResult r;
    r.corner = corner;
    r.window_mm =
        opt.window_mm > 0.0 ? opt.window_mm : 0.5 * std::min(corner.len_in_mm, corner.len_out_mm);
    const double cap = opt.capture_radius_mm > 0.0 ? opt.capture_radius_mm : r.window_mm;
    const Eigen::Vector3d& E = corner.point_mm;
    const Eigen::Vector3d a_pt = E - r.window_mm * corner.u_in;
    const Eigen::Vector3d b_pt = E + r.window_mm * corner.u_out;
    // Unit vector towards the outside of the corner, perpendicular to the outgoing segment.
    const Eigen::Vector3d w =
        (corner.u_in - corner.u_in.dot(corner.u_out) * corner.u_out).normalized();
    rep.corners.push_back(r);
    CornerResult& res = rep.corners.back();
    for (const auto& tr : cycles) {
      // Corners are visited in order, but every cycle is searched from its start: corner regions
      // are short and a rectangle has four corners, so this stays linear in practice.
      const auto ka = find_crossing(tr, 0, a_pt, corner.u_in, cap);
      const auto kb = ka ? find_crossing(tr, *ka, b_pt, corner.u_out, cap) : std::nullopt;
      if (!ka || !kb) {
        ++res.missing;
        continue;
      }
      double cr = std::numeric_limits<double>::infinity();
      std::size_t kc = *ka;
      for (std::size_t k = *ka; k <= *kb; ++k) {
        const double d = point_segment_distance(E, tr.p_mm.col(static_cast<Eigen::Index>(k)),
                                                tr.p_mm.col(static_cast<Eigen::Index>(k + 1)));
        if (d < cr) {
          cr = d;
          kc = k;
        }
      }
      double co = 0.0;
      for (std::size_t k = kc; k <= *kb + 1; ++k) {
        co = std::max(co, (tr.p_mm.col(static_cast<Eigen::Index>(k)) - E).dot(w));
      }
      res.cycles.push_back(tr.cycle);
      res.CR_mm.push_back(cr);
      res.CO_mm.push_back(co);
    }
    if (res.cycles.empty()) {
      throw Iso9283Error(
          Iso9283ErrorKind::kInsufficientData,
          "corner " + std::to_string(corner.index + 1) + " was not passed by any cycle (window " +
              std::to_string(res.window_mm) + " mm, capture " + std::to_string(cap) + " mm)");
    }
    for (std::size_t j = 0; j < res.cycles.size(); ++j) {
      if (opt.combination == CycleCombination::kMean) {
        res.CR += res.CR_mm[j] / static_cast<double>(res.cycles.size());
        res.CO += res.CO_mm[j] / static_cast<double>(res.cycles.size());
      } else {
        res.CR = std::max(res.CR, res.CR_mm[j]);
        res.CO = std::max(res.CO, res.CO_mm[j]);
      }
    }
    rep.CR_mm = std::max(rep.CR_mm, res.CR);
    rep.CO_mm = std::max(rep.CO_mm, res.CO);
  }
  return rep;
}

}  // namespace cellbench::iso9283
