#include "cellbench/iso9283/static_compliance.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {

ComplianceReport static_compliance(const std::vector<LoadStep>& steps) {
  std::map<int, Eigen::Vector3d> unloaded;
  for (const auto& s : steps) {
    if (!s.force_N.allFinite() || !s.p_mm.allFinite()) {
      throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                         "load step of cycle " + std::to_string(s.cycle) + ": non-finite value");
    }
    if (s.force_N.norm() == 0.0) unloaded[s.cycle] = s.p_mm;
  }
  static const char* const kNames[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  struct Acc {
    std::size_t n = 0;
    double fmax = 0.0;
    double ff = 0.0;
    Eigen::Vector3d fd = Eigen::Vector3d::Zero();
    double dmax = 0.0;
  };
  Acc acc[6];
  for (const auto& s : steps) {
    const double f = s.force_N.norm();
    if (f == 0.0) continue;
    Eigen::Index axis = 0;
    s.force_N.cwiseAbs().maxCoeff(&axis);
    if (std::sqrt(f * f - s.force_N(axis) * s.force_N(axis)) > 0.01 * f) {
      throw Iso9283Error(
          Iso9283ErrorKind::kInvalidInput,
          "load step of cycle " + std::to_string(s.cycle) + ": the load is not along a base axis");
    }
    const auto it = unloaded.find(s.cycle);
    if (it == unloaded.end()) {
      throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                         "cycle " + std::to_string(s.cycle) + " has no unloaded reference step");
    }
    const int idx = static_cast<int>(2 * axis) + (s.force_N(axis) < 0.0 ? 1 : 0);
    const Eigen::Vector3d d = s.p_mm - it->second;
    Acc& a = acc[idx];
    ++a.n;
    a.fmax = std::max(a.fmax, f);
    a.ff += f * f;
    a.fd += f * d;
    a.dmax = std::max(a.dmax, d.norm());
  }
  ComplianceReport rep;
  for (int i = 0; i < 6; ++i) {
    if (acc[i].n == 0) continue;
    ComplianceDirection c;
    c.direction = kNames[i];
    c.steps = acc[i].n;
    c.max_force_N = acc[i].fmax;
    c.compliance_mm_per_N = acc[i].fd / acc[i].ff;
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    dir(i / 2) = (i % 2) ? -1.0 : 1.0;
    c.compliance_along_mm_per_N = c.compliance_mm_per_N.dot(dir);
    c.max_displacement_mm = acc[i].dmax;
    rep.directions.push_back(c);
  }
  if (rep.directions.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData, "no loaded steps");
  }
  return rep;
}

}  // namespace cellbench::iso9283
